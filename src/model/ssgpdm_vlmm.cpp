#include "model/ssgpdm_vlmm.hpp"

#include <optional>
#include <stdexcept>

#include "audio/features.hpp"
#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "core/parallel.hpp"
#include "model/filter.hpp"
#include "phonetics/phones.hpp"
#include "phonetics/viseme_context.hpp"

namespace talkhead {
namespace {

// A run's first (or only) latent point: the point problem started where the model maps the audio.
Eigen::VectorXd first_point(const gp::Sgpdm& gp, const Eigen::VectorXd& y, const gp::VisualConstraint* c,
                            const SynthesisOptions& o) {
  return gp.optimise_point(y, gp.start_latent(y), c, o.iterations, o.first_point_prior);
}

}  // namespace

std::vector<int> SsgpdmVlmm::frame_states(const std::vector<std::string>& phones, std::size_t* unseen) const {
  const TokenSequence tokens(phones.begin(), phones.end());
  std::vector<int> state(tokens.size(), Vlmm::kStart);
  *unseen = 0;
  for (const auto& t : tokens) *unseen += vlmm.token_id(t) < 0;
  if (switching == Switching::phoneme) {
    for (std::size_t k = 0; k < tokens.size(); ++k) {
      int id = vlmm.token_id(tokens[k]);
      int s = id < 0 ? -1 : vlmm.find_state({id});
      state[k] = s < 0 ? Vlmm::kStart : s;
    }
    return state;
  }
  for (const auto& o : vlmm.segment(tokens))
    for (std::size_t k = o.start; k < o.end; ++k) state[k] = o.state;
  return state;
}

Eigen::MatrixXd SsgpdmVlmm::state_inputs(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones) const {
  Eigen::MatrixXd y = stack_context(audio, audio_context);
  const auto offsets = context_offsets(label_context, label_step);
  if (offsets.empty()) return y;
  if (phones.size() != static_cast<std::size_t>(y.rows()))
    throw InputError("synthesis input", "needs one label per audio frame");
  Eigen::MatrixXd out(y.rows(), y.cols() + static_cast<Eigen::Index>(offsets.size() * viseme_classes().size()));
  out << y, viseme_context(phones, offsets);
  return out;
}

Eigen::Index SsgpdmVlmm::input_width(Eigen::Index audio_dims) const {
  return audio_dims * (2 * audio_context + 1) +
         static_cast<Eigen::Index>(context_offsets(label_context, label_step).size() * viseme_classes().size());
}

Eigen::MatrixXd SsgpdmVlmm::synthesise(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                                       SsgpdmAlgorithm algorithm, const SynthesisOptions& options) const {
  options.validate();
  const std::size_t T = phones.size();
  if (T == 0 || static_cast<std::size_t>(audio.rows()) != T)
    throw InputError("synthesis input", "needs one label per audio frame (" + std::to_string(audio.rows()) +
                                            " frames, " + std::to_string(T) + " labels)");
  if (audio.cols() != audio_dims)
    throw InputError("audio features", "have " + std::to_string(audio.cols()) + " coefficients, the model " +
                                           std::to_string(audio_dims));
  if (std::all_of(phones.begin(), phones.end(), [](const std::string& p) { return p == "SIL"; }))
    throw InputError("synthesis input", "no speech: every frame is silence");
  SerialBlas serial;  // products here are small: BLAS threads would only add overhead
  std::size_t unseen = 0;
  const Eigen::MatrixXd Z =
      synthesise_runs(state_inputs(audio, phones), frame_states(phones, &unseen), nullptr, algorithm, options);
  return zero_phase_lowpass(Z, options.lowpass_hz, kFrameRate);
}

Eigen::MatrixXd SsgpdmVlmm::synthesise_runs(const Eigen::MatrixXd& Y, const std::vector<int>& states,
                                            const Eigen::RowVectorXd* previous, SsgpdmAlgorithm algorithm,
                                            const SynthesisOptions& options) const {
  const std::size_t T = states.size();
  if (static_cast<std::size_t>(Y.rows()) != T) throw std::logic_error("synthesise_runs: one input row per state");
  Eigen::MatrixXd Z(T, visual_params);
  // Runs of frames sharing one model: each is one point or sequence problem.
  for (std::size_t a = 0; a < T;) {
    std::size_t b = a + 1;
    while (b < T && states[b] == states[a]) ++b;
    const gp::Sgpdm& gp = sgpdm(states[a]);
    std::optional<gp::VisualConstraint> smooth;
    if (options.smoothness && a > 0) smooth = gp::VisualConstraint{Z.row(a - 1).transpose(), 0};
    if (options.smoothness && a == 0 && previous) smooth = gp::VisualConstraint{previous->transpose(), 0};
    const gp::VisualConstraint* c = smooth ? &*smooth : nullptr;
    gp::Matrix X(b - a, gp.latent_dim());
    if (algorithm == SsgpdmAlgorithm::optimise) {
      if (b - a == 1) {
        X.row(0) = first_point(gp, Y.row(a).transpose(), c, options).transpose();
      } else {
        gp::Matrix X0(b - a, gp.latent_dim());
        for (std::size_t t = a; t < b; ++t) X0.row(t - a) = gp.start_latent(Y.row(t).transpose()).transpose();
        X = gp.optimise_sequence(Y.middleRows(a, b - a), X0, c, options.iterations, options.first_point_prior);
      }
    } else {
      X.row(0) = first_point(gp, Y.row(a).transpose(), c, options).transpose();
      for (std::size_t t = a + 1; t < b; ++t) X.row(t - a) = gp.predict_next(X.row(t - a - 1).transpose()).transpose();
    }
    for (std::size_t t = a; t < b; ++t) Z.row(t) = gp.predict_visual(X.row(t - a).transpose()).transpose();
    a = b;
  }
  return Z;
}

std::string SsgpdmMethod::name() const {
  return std::string("ssgpdm-") + (model_->switching == Switching::vlmm ? "vlmm" : "phoneme") +
         (algorithm_ == SsgpdmAlgorithm::optimise ? "-optimise" : "-predict");
}

std::string SsgpdmMethod::settings() const {
  return "states=" + std::to_string(model_->fallback.size()) + " audio=" + std::to_string(model_->audio_context) +
         " labels=" + std::to_string(model_->label_context) + "/" + std::to_string(model_->label_step);
}

}  // namespace talkhead
