#include "methods/window_networks.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace talkhead {
namespace {

// A network record's input kind: phones alone, every audio coefficient (files before model
// version 12), or the first N (an int32 N follows).
enum InputKind : std::uint8_t { kPhonesAlone = 0, kAllCoefficients = 1, kLeadingCoefficients = 2 };

// A frame's inputs: its phone's one-hot row (when the network uses phones), then the first
// `coefficients` of its audio row (all for 0; when the network uses audio), copied once.
Eigen::MatrixXd network_inputs(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                               const std::vector<std::string>& alphabet, bool phones_in, bool audio_in,
                               int coefficients) {
  if (!phones_in) return leading_coefficients(audio, coefficients);
  Eigen::MatrixXd h = frame_inputs(audio, phones, alphabet, true);
  if (!audio_in) return h;
  const Eigen::Index A = leading_count(coefficients, audio.cols());
  Eigen::MatrixXd both(h.rows(), h.cols() + A);
  both << h, audio.leftCols(A);
  return both;
}

class WindowNetworkMethod : public Method {
 public:
  WindowNetworkMethod(std::string name, std::vector<std::string> alphabet, bool with_audio, int coefficients,
                      nn::WindowNetwork net)
      : name_(std::move(name)),
        alphabet_(std::move(alphabet)),
        with_audio_(with_audio),
        coefficients_(coefficients),
        net_(std::move(net)) {}
  std::string name() const override { return name_; }
  std::string settings() const override {
    return net_.settings() + (with_audio_ && coefficients_ ? " mfcc=" + std::to_string(coefficients_) : "");
  }
  bool fits(Eigen::Index audio_dims, Eigen::Index params) const override {
    const Eigen::Index D = uses_phones() ? static_cast<Eigen::Index>(alphabet_.size()) + 1 : 0;
    const Eigen::Index A = coefficients_ ? coefficients_ : audio_dims;
    return A <= audio_dims && net_.input_dims() == D + (with_audio_ ? A : 0) && net_.output_dims() == params;
  }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                          const SynthesisOptions&) const override {
    return net_.predict(network_inputs(audio, phones, alphabet_, uses_phones(), with_audio_, coefficients_));
  }
  // A frame is the mean of the 2M+1 output windows over it, each of 2K+1 input frames.
  int context_frames() const override { return net_.options().input_context + net_.options().output_context; }
  void write(BinaryWriter& w) const override {
    w.put_string(name_);
    write_alphabet(w, alphabet_);
    w.put<std::uint8_t>(!with_audio_ ? kPhonesAlone : coefficients_ ? kLeadingCoefficients : kAllCoefficients);
    if (with_audio_ && coefficients_) w.put<std::int32_t>(coefficients_);
    net_.write(w);
  }
  bool uses_phones() const { return name_ != "dnn-window-audio"; }

 private:
  std::string name_;
  std::vector<std::string> alphabet_;
  bool with_audio_;
  int coefficients_;  // the first N MFCC coefficients it reads; 0: all
  nn::WindowNetwork net_;
};

std::vector<Eigen::MatrixXd> inputs_of(const MethodTrainingData& d, const std::vector<std::string>& alphabet, bool one_hot,
                                       bool with_audio, int coefficients, std::size_t first, std::size_t end) {
  std::vector<Eigen::MatrixXd> out;
  for (std::size_t i = first; i < end; ++i)
    out.push_back(network_inputs(d.audio[i], d.phones[i], alphabet, one_hot, with_audio, coefficients));
  return out;
}

}  // namespace

namespace {

// What a network learns from and stops early on: the validation utterances, or when there are
// none the last tenth of the training ones (which it then does not learn from).
struct NetworkSplit {
  MethodTrainingData learn;
  const MethodTrainingData* heldout = nullptr;
  std::size_t held_first = 0, held_end = 0;
  std::vector<Eigen::MatrixXd> held_targets;
};

void check_sentences(const MethodTrainingData& train) {
  if (train.audio.empty()) throw InputError("network training", "no training sentences");
}

// Requires training sentences (check_sentences).
NetworkSplit split_for_network(const MethodTrainingData& train, const MethodTrainingData& validation) {
  const std::size_t n = train.audio.size();
  NetworkSplit s;
  std::size_t used = n;
  s.heldout = &validation;
  if (validation.audio.empty()) {
    if (n < 2) throw InputError("network training", "needs validation sentences or two training sentences");
    used = n - std::max<std::size_t>(1, n / 10);
    s.heldout = &train;
    s.held_first = used;
  }
  s.held_end = s.heldout == &train ? n : validation.audio.size();
  s.learn = with_other_voices(train, 0, used);
  s.held_targets.assign(s.heldout->visual.begin() + s.held_first, s.heldout->visual.begin() + s.held_end);
  return s;
}

class ConvNetworkMethod : public Method {
 public:
  ConvNetworkMethod(std::vector<std::string> alphabet, int coefficients, nn::ConvNetwork net)
      : alphabet_(std::move(alphabet)), coefficients_(coefficients), net_(std::move(net)) {}
  std::string name() const override { return "dnn-conv"; }
  std::string settings() const override {
    return net_.settings() + (coefficients_ ? " mfcc=" + std::to_string(coefficients_) : "");
  }
  bool fits(Eigen::Index audio_dims, Eigen::Index params) const override {
    const Eigen::Index A = coefficients_ ? coefficients_ : audio_dims;
    return A <= audio_dims && net_.input_dims() == static_cast<Eigen::Index>(alphabet_.size()) + 1 + A &&
           net_.output_dims() == params;
  }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                          const SynthesisOptions&) const override {
    return net_.predict(network_inputs(audio, phones, alphabet_, true, true, coefficients_));
  }
  int context_frames() const override { return nn::receptive_radius(net_.options().depth); }
  void write(BinaryWriter& w) const override {
    w.put_string(name());
    write_alphabet(w, alphabet_);
    w.put<std::int32_t>(coefficients_);
    net_.write(w);
  }

 private:
  std::vector<std::string> alphabet_;
  int coefficients_;  // the first N MFCC coefficients it reads; 0: all
  nn::ConvNetwork net_;
};

}  // namespace

MethodPtr train_window_network(const std::string& name, const MethodTrainingData& train, const MethodTrainingData& validation,
                                 const nn::WindowNetworkOptions& options, bool phones_with_audio, int coefficients) {
  const bool one_hot = name != "dnn-window-audio";
  const bool with_audio = name == "dnn-window-audio" || (name == "dnn-window" && phones_with_audio);
  const std::vector<std::string> alphabet = one_hot ? phone_alphabet(train) : std::vector<std::string>{};
  check_sentences(train);
  if (with_audio) check_coefficients(coefficients, train.audio[0].cols());
  NetworkSplit s = split_for_network(train, validation);
  nn::WindowNetwork net = nn::WindowNetwork::train(
      inputs_of(s.learn, alphabet, one_hot, with_audio, coefficients, 0, s.learn.audio.size()), s.learn.visual,
      inputs_of(*s.heldout, alphabet, one_hot, with_audio, coefficients, s.held_first, s.held_end), s.held_targets,
      options);
  return std::make_shared<WindowNetworkMethod>(name, alphabet, with_audio, with_audio ? coefficients : 0, std::move(net));
}

MethodPtr train_conv_network(const MethodTrainingData& train, const MethodTrainingData& validation,
                             const nn::ConvNetworkOptions& options, int coefficients) {
  const std::vector<std::string> alphabet = phone_alphabet(train);
  check_sentences(train);
  check_coefficients(coefficients, train.audio[0].cols());
  NetworkSplit s = split_for_network(train, validation);
  nn::ConvNetwork net = nn::ConvNetwork::train(
      inputs_of(s.learn, alphabet, true, true, coefficients, 0, s.learn.audio.size()), s.learn.visual,
      inputs_of(*s.heldout, alphabet, true, true, coefficients, s.held_first, s.held_end), s.held_targets, options);
  return std::make_shared<ConvNetworkMethod>(alphabet, coefficients, std::move(net));
}

MethodPtr read_conv_network(BinaryReader& r) {
  std::vector<std::string> alphabet = read_alphabet(r);
  const auto coefficients = r.get<std::int32_t>();
  if (coefficients < 0 || coefficients > 1000) r.fail("has a bad network coefficient count");
  return std::make_shared<ConvNetworkMethod>(std::move(alphabet), coefficients, nn::ConvNetwork::read(r));
}

MethodPtr read_window_network(const std::string& name, BinaryReader& r) {
  std::vector<std::string> alphabet = read_alphabet(r);
  const auto kind = r.get<std::uint8_t>();
  if (kind > kLeadingCoefficients || (name == "dnn-window-audio" && kind == kPhonesAlone) ||
      (name == "dnn-window-phones" && kind != kPhonesAlone))
    r.fail("has a bad network input kind");
  const int coefficients = kind == kLeadingCoefficients ? read_coefficient_count(r) : 0;
  return std::make_shared<WindowNetworkMethod>(name, std::move(alphabet), kind != kPhonesAlone, coefficients,
                                               nn::WindowNetwork::read(r));
}

}  // namespace talkhead
