// Synthesis (section 4.2): VLMM states, nearest-neighbour initial latent points, Algorithm 1
// (sequential optimisation) or Algorithm 2 (sequential prediction), the smoothness term, the
// visual mean prediction (eq. 14) and the zero-phase low-pass filter.
//
// The smoothness term, as read here: when the latent points of a run of frames of state pi_t
// are inferred, the visual features z_{t-1} already synthesised for the frame before the run
// (from the previous state's model, eq. 14) are added as an observation of the run's first
// latent point under pi_t's visual GP, i.e. the objective gains -log p(z_{t-1} | x_first,
// Z_pi_t, X_pi_t). This pulls the new state's first frame towards the previous frame's face,
// which is the continuity the paper asks of it (its formula names the previous state's GP and
// point, which would make the factor a constant of the optimisation).
#include <algorithm>
#include <stdexcept>

#include "audio/features.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "model/filter.hpp"
#include "model/talking_head.hpp"
#include "phonetics/phones.hpp"
#include "phonetics/viseme_context.hpp"
#include "core/frame_rate.hpp"

namespace talkhead {

Eigen::MatrixXd TalkingHeadModel::normalise_audio(const FeatureMatrix& audio) const {
  if (audio.cols() != audio_mean_.size())
    throw InputError("audio features", "have " + std::to_string(audio.cols()) + " coefficients, the model " +
                                           std::to_string(audio_mean_.size()));
  Eigen::MatrixXd y = audio;
  y.rowwise() -= audio_mean_;
  return y.array().rowwise() / audio_sd_.array();
}


Eigen::MatrixXd TalkingHeadModel::state_audio(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels) const {
  Eigen::MatrixXd y = stack_context(normalise_audio(audio), audio_context_);
  const auto offsets = context_offsets(label_context_, label_step_);
  if (offsets.empty()) return y;
  if (labels.size() != static_cast<std::size_t>(y.rows()))
    throw InputError("synthesis input", "needs one label per audio frame");
  Eigen::MatrixXd out(y.rows(), y.cols() + static_cast<Eigen::Index>(offsets.size() * viseme_classes().size()));
  std::vector<std::string> phones;
  for (const auto& l : labels) phones.push_back(l.phone);
  out << y, viseme_context(phones, offsets);
  return out;
}

Eigen::Index TalkingHeadModel::state_audio_width() const {
  return audio_mean_.size() * (2 * audio_context_ + 1) +
         static_cast<Eigen::Index>(context_offsets(label_context_, label_step_).size() * viseme_classes().size());
}

std::vector<int> TalkingHeadModel::frame_states(const std::vector<FrameLabel>& labels, std::size_t* unseen) const {
  TokenSequence tokens;
  for (const auto& l : labels) tokens.push_back(l.phone);
  std::vector<int> state(tokens.size(), Vlmm::kStart);
  *unseen = 0;
  for (const auto& t : tokens) *unseen += vlmm_.token_id(t) < 0;
  if (switching_ == Switching::phoneme) {
    for (std::size_t k = 0; k < tokens.size(); ++k) {
      int id = vlmm_.token_id(tokens[k]);
      int s = id < 0 ? -1 : vlmm_.find_state({id});
      state[k] = s < 0 ? Vlmm::kStart : s;
    }
    return state;
  }
  for (const auto& o : vlmm_.segment(tokens))
    for (std::size_t k = o.start; k < o.end; ++k) state[k] = o.state;
  return state;
}

void SynthesisOptions::validate() const {
  if (!(lowpass_hz >= 0 && lowpass_hz < 12.5))
    throw InputError("options", "low-pass cutoff must be in [0, 12.5) Hz (0 = off; 12.5 Hz is the Nyquist rate)");
  if (iterations < 0) throw InputError("options", "iterations must be >= 0");
}

namespace {
// A run's first (or only) latent point: the point problem started where the model maps the audio.
Eigen::VectorXd first_point(const gp::Sgpdm& gp, const Eigen::VectorXd& y, const gp::VisualConstraint* c,
                            const SynthesisOptions& o) {
  return gp.optimise_point(y, gp.start_latent(y), c, o.iterations, o.first_point_prior);
}
}  // namespace

SynthesisResult TalkingHeadModel::synthesize(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels,
                                             const SynthesisOptions& options) const {
  options.validate();
  const std::size_t T = labels.size();
  if (T == 0 || static_cast<std::size_t>(audio.rows()) != T)
    throw InputError("synthesis input", "needs one label per audio frame (" + std::to_string(audio.rows()) +
                                            " frames, " + std::to_string(T) + " labels)");
  bool speech = false;
  for (const auto& l : labels) speech |= l.phone != "SIL";
  if (!speech) throw InputError("synthesis input", "no speech: every frame is silence");
  SerialBlas serial;  // products here are small: BLAS threads would only add overhead
  SynthesisResult r;
  r.method = methods()[options.method == SynthesisMethod::optimise ? 0 : 1];
  r.frame_state = frame_states(labels, &r.unseen_phone_frames);
  r.model_state.resize(T);
  for (std::size_t k = 0; k < T; ++k) r.model_state[k] = fallback_[r.frame_state[k]];
  const Eigen::MatrixXd Z = synthesise_runs(state_audio(audio, labels), r.frame_state, nullptr, options);
  r.features = zero_phase_lowpass(Z, options.lowpass_hz, kFrameRate);
  // Finite inputs and a trained model give finite features; a damaged or crafted model file
  // that passed the load checks may not, and is reported instead of animated.
  if (!r.features.allFinite()) throw InputError(origin_, "synthesis gave non-finite values (a damaged model?)");
  r.params = to_params(r.features);
  return r;
}

Eigen::MatrixXd TalkingHeadModel::synthesise_runs(const Eigen::MatrixXd& Y, const std::vector<int>& states,
                                                  const Eigen::RowVectorXd* previous,
                                                  const SynthesisOptions& options) const {
  const std::size_t T = states.size();
  if (static_cast<std::size_t>(Y.rows()) != T) throw std::logic_error("synthesise_runs: one input row per state");
  Eigen::MatrixXd Z(T, aam_.params());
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
    if (options.method == SynthesisMethod::optimise) {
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

const char* to_string(LabelOrigin origin) { return origin == LabelOrigin::aligned ? "aligned" : "recognised"; }

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {
      "ssgpdm-vlmm-optimise", "ssgpdm-vlmm-predict", "ssgpdm-phoneme-optimise", "ssgpdm-phoneme-predict",
      "mean-face",            "window-regression",   "phone-regression",        "voice-puppetry",
      "dnn-window",           "dnn-window-audio",    "dnn-stream"};
  return names;
}

std::vector<std::string> TalkingHeadModel::methods() const {
  const std::string kind = switching_ == Switching::vlmm ? "vlmm" : "phoneme";
  std::vector<std::string> out = {"ssgpdm-" + kind + "-optimise", "ssgpdm-" + kind + "-predict"};
  for (const auto& b : baselines_) out.push_back(b->name());
  return out;
}

void TalkingHeadModel::set_method_scores(std::vector<MethodScore> scores) {
  const auto names = methods();
  for (const auto& s : scores)
    if (std::find(names.begin(), names.end(), s.method) == names.end())
      throw InputError("method scores", "the model has no method '" + s.method + "'");
  method_scores_ = std::move(scores);
}

std::string TalkingHeadModel::default_method(LabelOrigin labels) const {
  const MethodScore* best = nullptr;
  for (const auto& s : method_scores_)
    if (s.labels == labels && (!best || s.acc > best->acc)) best = &s;
  return best ? best->method : methods().front();
}

namespace {

InputError no_such_method(const std::string& method, const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return InputError("method", "the model has no method '" + method + "' (it has " + list + ")");
}

}  // namespace

SynthesisResult TalkingHeadModel::animate(const std::string& method, const FeatureMatrix& audio,
                                          const std::vector<FrameLabel>& labels,
                                          const SynthesisOptions& options) const {
  const auto names = methods();
  if (method == names[0] || method == names[1]) {
    SynthesisOptions o = options;
    o.method = method == names[0] ? SynthesisMethod::optimise : SynthesisMethod::predict;
    SynthesisResult r = synthesize(audio, labels, o);
    r.method = method;
    return r;
  }
  for (const auto& b : baselines_)
    if (b->name() == method) {
      SynthesisResult r;
      r.method = method;
      r.features = predict_baseline(*b, audio, labels);
      r.frame_state = frame_states(labels, &r.unseen_phone_frames);
      r.model_state.assign(labels.size(), -1);
      r.params = to_params(r.features);
      return r;
    }
  throw no_such_method(method, names);
}

int TalkingHeadModel::context_frames(const std::string& method) const {
  for (const auto& b : baselines_)
    if (b->name() == method) return b->context_frames();
  const auto names = methods();
  if (method == names[0] || method == names[1]) return -1;
  throw no_such_method(method, names);
}

Eigen::MatrixXd TalkingHeadModel::predict_baseline(const Baseline& b, const FeatureMatrix& audio,
                                                  const std::vector<FrameLabel>& labels) const {
  std::vector<std::string> phones;
  for (const auto& l : labels) phones.push_back(l.phone);
  if (phones.size() != static_cast<std::size_t>(audio.rows()))
    throw InputError("synthesis input", "needs one label per audio frame");
  Eigen::MatrixXd out = b.predict(normalise_audio(audio), phones);
  if (!out.allFinite()) throw InputError(origin_, b.name() + " gave non-finite values (a damaged model?)");
  return out;
}

Eigen::MatrixXd TalkingHeadModel::to_params(const Eigen::MatrixXd& features) const {
  Eigen::MatrixXd params = features * visual_scale_;
  // A crafted scale can overflow finite features (found by fuzz_model_content).
  if (!params.allFinite()) throw InputError(origin_, "AAM parameters are not finite (a damaged model?)");
  return params;
}

Shape TalkingHeadModel::landmarks68(const Eigen::RowVectorXd& params) const {
  if (background_landmarks_.rows() != 68) throw std::logic_error("landmarks68: the model has no background landmarks");
  const Shape moved = background_pose_.apply(aam_.shape_of(params.transpose()));
  Shape all = background_landmarks_;
  const auto& ids = aam_.points().indices;
  for (std::size_t i = 0; i < ids.size(); ++i) all.row(ids[i]) = moved.row(static_cast<Eigen::Index>(i));
  return all;
}

const Eigen::MatrixXd& TalkingHeadModel::reference_features() const { return reference_; }

Eigen::MatrixXd TalkingHeadModel::sample_training_frames(std::size_t max_frames) const {
  std::vector<const gp::Sgpdm*> trained;
  std::size_t total = 0;
  for (const auto& m : models_.all())
    if (m) {
      trained.push_back(&*m);
      total += static_cast<std::size_t>(m->size());
    }
  const std::size_t n = max_frames == 0 || total <= max_frames ? total : max_frames;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(n), aam_.params());
  // Row k is training vector k * total / n, counted over the state models in state order.
  std::size_t s = 0, first = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t g = k * total / n;
    while (g >= first + static_cast<std::size_t>(trained[s]->size())) first += static_cast<std::size_t>(trained[s++]->size());
    out.row(static_cast<Eigen::Index>(k)) = trained[s]->visual_vector(static_cast<Eigen::Index>(g - first));
  }
  return out;
}

Eigen::MatrixXd TalkingHeadModel::ground_truth(const SentenceFit& fit) const {
  Eigen::MatrixXd p = fit.params;
  if (pose_normalise_) normalise_pose(p);
  return p / visual_scale_;
}

}  // namespace talkhead
