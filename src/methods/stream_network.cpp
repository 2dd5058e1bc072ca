#include "methods/stream_network.hpp"

#include "core/error.hpp"

namespace talkhead {
namespace {

// `rows` copies of the first row, then the matrix: frame u's window is then centred on row u.
Eigen::MatrixXd front_padded(const Eigen::MatrixXd& m, int rows) {
  Eigen::MatrixXd out(m.rows() + rows, m.cols());
  out.topRows(rows) = m.row(0).replicate(rows, 1);
  out.bottomRows(m.rows()) = m;
  return out;
}

// The matrix, then `rows` copies of its last row: targets as long as the padded inputs.
Eigen::MatrixXd end_padded(const Eigen::MatrixXd& m, int rows) {
  Eigen::MatrixXd out(m.rows() + rows, m.cols());
  out.topRows(m.rows()) = m;
  out.bottomRows(rows) = m.row(m.rows() - 1).replicate(rows, 1);
  return out;
}

// A record that starts with this in place of the look-ahead names the network's MFCC
// coefficients next, then the look-ahead (files before model version 12 start with the
// look-ahead, and read every coefficient).
constexpr std::int32_t kCoefficientsTag = -1;

void check(const nn::WindowNetworkOptions& o, int lookahead) {
  o.validate();
  if (o.output_context != 0) throw InputError("options", "the stream network has one output frame per window");
  if (lookahead < 0 || lookahead > o.input_context)
    throw InputError("options", "the stream network's look-ahead must be 0..its input context");
}

}  // namespace

StreamNetwork::StreamNetwork(int lookahead, int coefficients, nn::WindowNetwork net)
    : lookahead_(lookahead), coefficients_(coefficients), net_(std::move(net)) {}

std::string StreamNetwork::settings() const {
  return net_.settings() + " lookahead=" + std::to_string(lookahead_) +
         (coefficients_ ? " mfcc=" + std::to_string(coefficients_) : "");
}

bool StreamNetwork::fits(Eigen::Index audio_dims, Eigen::Index params) const {
  const Eigen::Index A = coefficients_ ? coefficients_ : audio_dims;
  return A <= audio_dims && net_.input_dims() == A && net_.output_dims() == params;
}

Eigen::MatrixXd StreamNetwork::predict(const Eigen::MatrixXd& audio, const std::vector<std::string>&,
                          const SynthesisOptions&) const {
  if (audio.rows() == 0) throw InputError("network", "no frames");
  return net_.predict(front_padded(leading_coefficients(audio, coefficients_), shift())).topRows(audio.rows());
}

Eigen::RowVectorXd StreamNetwork::predict_window(const Eigen::MatrixXd& window) const {
  if (window.rows() != past() + lookahead_ + 1) throw InputError("network", "a stream window of another length");
  return net_.predict(leading_coefficients(window, coefficients_)).row(net_.options().input_context);
}

void StreamNetwork::write(BinaryWriter& w) const {
  w.put_string(name());
  if (coefficients_) {
    w.put<std::int32_t>(kCoefficientsTag);
    w.put<std::int32_t>(coefficients_);
  }
  w.put<std::int32_t>(lookahead_);
  net_.write(w);
}

MethodPtr train_stream_network(const MethodTrainingData& train, const MethodTrainingData& validation,
                                 const nn::WindowNetworkOptions& options, int lookahead, int coefficients) {
  check(options, lookahead);
  const int shift = options.input_context - lookahead;
  auto pairs = [&](const MethodTrainingData& d, std::size_t first, std::size_t end, std::vector<Eigen::MatrixXd>& in,
                   std::vector<Eigen::MatrixXd>& out) {
    for (std::size_t i = first; i < end; ++i) {
      in.push_back(front_padded(leading_coefficients(d.audio[i], coefficients), shift));
      out.push_back(end_padded(d.visual[i], shift));
    }
  };
  const std::size_t n = train.audio.size();
  if (n == 0) throw InputError("network training", "no training sentences");
  check_coefficients(coefficients, train.audio[0].cols());
  std::vector<Eigen::MatrixXd> in, out, held_in, held_out;
  std::size_t used = n;  // the last tenth held out when there are no validation sentences
  if (validation.audio.empty()) {
    if (n < 2) throw InputError("network training", "needs validation sentences or two training sentences");
    used = n - std::max<std::size_t>(1, n / 10);
    pairs(train, used, n, held_in, held_out);
  } else {
    pairs(validation, 0, validation.audio.size(), held_in, held_out);
  }
  const MethodTrainingData learn = with_other_voices(train, 0, used);
  pairs(learn, 0, learn.audio.size(), in, out);
  return std::make_shared<StreamNetwork>(lookahead, coefficients,
                                         nn::WindowNetwork::train(in, out, held_in, held_out, options));
}

MethodPtr read_stream_network(BinaryReader& r) {
  int coefficients = 0, lookahead = r.get<std::int32_t>();
  if (lookahead == kCoefficientsTag) {
    coefficients = read_coefficient_count(r);
    lookahead = r.get<std::int32_t>();
  }
  nn::WindowNetwork net = nn::WindowNetwork::read(r);
  if (net.options().output_context != 0 || lookahead < 0 || lookahead > net.options().input_context)
    r.fail("has a bad stream network");
  return std::make_shared<StreamNetwork>(lookahead, coefficients, std::move(net));
}

}  // namespace talkhead
