// Synthesis by any method a talking head holds: the method resolved by name or alias, its
// frames predicted from the normalised MFCC and the phones, the VLMM states of the labels,
// the features turned into AAM parameters.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error.hpp"
#include "model/talking_head.hpp"

namespace talkhead {
namespace {

std::vector<std::string> phones_of(const std::vector<FrameLabel>& labels) {
  std::vector<std::string> phones;
  phones.reserve(labels.size());
  for (const auto& l : labels) phones.push_back(l.phone);
  return phones;
}

}  // namespace

Eigen::MatrixXd TalkingHeadModel::normalise_audio(const FeatureMatrix& audio) const {
  if (audio.cols() != audio_mean_.size())
    throw InputError("audio features", "have " + std::to_string(audio.cols()) + " coefficients, the model " +
                                           std::to_string(audio_mean_.size()));
  Eigen::MatrixXd y = audio;
  y.rowwise() -= audio_mean_;
  return y.array().rowwise() / audio_sd_.array();
}

Eigen::MatrixXd TalkingHeadModel::state_audio(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels) const {
  return ssgpdm_->state_inputs(normalise_audio(audio), phones_of(labels));
}

std::vector<int> TalkingHeadModel::frame_states(const std::vector<FrameLabel>& labels, std::size_t* unseen) const {
  return ssgpdm_->frame_states(phones_of(labels), unseen);
}

const char* to_string(LabelOrigin origin) { return origin == LabelOrigin::aligned ? "aligned" : "recognised"; }

std::string TalkingHeadModel::paper_method() const {
  return SsgpdmMethod(ssgpdm_, SsgpdmAlgorithm::optimise).name();
}

std::vector<std::string> TalkingHeadModel::methods() const {
  std::vector<std::string> out;
  for (const auto& m : methods_) out.push_back(m->name());
  return out;
}

bool TalkingHeadModel::has_state_models() const { return ssgpdm_->models.has(Vlmm::kStart); }

void TalkingHeadModel::assemble_methods(bool state_models) {
  methods_.clear();
  if (state_models)
    for (auto algorithm : {SsgpdmAlgorithm::optimise, SsgpdmAlgorithm::predict})
      methods_.push_back(std::make_shared<SsgpdmMethod>(ssgpdm_, algorithm));
  methods_.insert(methods_.end(), trained_.begin(), trained_.end());
}

const Method* TalkingHeadModel::find_method(const std::string& name) const {
  for (const auto& m : methods_)
    if (m->name() == name) return m.get();
  // An alias names a row of the registry; this model holds at most one row of each alias.
  for (const auto& m : methods_) {
    const MethodType* t = find_method_type(m->name());
    if (t && std::find(t->aliases.begin(), t->aliases.end(), name) != t->aliases.end()) return m.get();
  }
  return nullptr;
}

const Method& TalkingHeadModel::method(const std::string& name) const {
  if (const Method* m = find_method(name)) return *m;
  std::string list;
  for (const auto& n : methods()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("method", "the model has no method '" + name + "' (it has " + list + ")");
}

void TalkingHeadModel::set_method_scores(std::vector<MethodScore> scores) {
  const auto names = methods();
  for (const auto& s : scores)
    if (std::find(names.begin(), names.end(), s.method) == names.end())
      throw InputError("method scores", "the model has no method '" + s.method + "'");
  method_scores_ = std::move(scores);
}

std::string TalkingHeadModel::default_method(LabelOrigin labels, bool foreign_voice) const {
  const auto best_of = [&](bool deaf_only) {
    const MethodScore* best = nullptr;
    for (const auto& s : method_scores_) {
      const MethodType* type = find_method_type(s.method);
      const bool deaf = type && hears_no_voice(*type);
      if (s.labels == labels && (deaf || !deaf_only) && (!best || s.acc > best->acc)) best = &s;
    }
    return best;
  };
  const MethodScore* best = foreign_voice && labels == LabelOrigin::aligned ? best_of(true) : nullptr;
  if (!best) best = best_of(false);
  if (best) return best->method;
  return has_state_models() || methods_.empty() ? paper_method() : methods_.front()->name();
}

Eigen::MatrixXd TalkingHeadModel::speech_frames(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels) {
  const auto n = std::min<std::size_t>(labels.size(), static_cast<std::size_t>(audio.rows()));
  std::vector<Eigen::Index> speech;
  for (std::size_t t = 0; t < n; ++t)
    if (labels[t].phone != "SIL") speech.push_back(static_cast<Eigen::Index>(t));
  return audio(speech, Eigen::all);
}

std::optional<double> TalkingHeadModel::voice_ratio(const FeatureMatrix& audio,
                                                    const std::vector<FrameLabel>& labels) const {
  if (!voice_.calibrated() || audio.cols() != voice_.width()) return std::nullopt;
  // speech_frames() reads as many labels as the audio has rows: the first minute's.
  const auto n = std::min<Eigen::Index>(audio.rows(), static_cast<Eigen::Index>(kVoiceJudgedFrames));
  return voice_.ratio(speech_frames(audio.topRows(n), labels));
}

SynthesisResult TalkingHeadModel::animate(const std::string& name, const FeatureMatrix& audio,
                                          const std::vector<FrameLabel>& labels,
                                          const SynthesisOptions& options) const {
  const Method& m = method(name);
  const std::vector<std::string> phones = phones_of(labels);
  if (phones.size() != static_cast<std::size_t>(audio.rows()))
    throw InputError("synthesis input", "needs one label per audio frame (" + std::to_string(audio.rows()) +
                                            " frames, " + std::to_string(phones.size()) + " labels)");
  SynthesisResult r;
  r.method = m.name();
  r.features = m.predict(normalise_audio(audio), phones, options);
  // Finite inputs and a trained model give finite features; a damaged or crafted model file
  // that passed the load checks may not, and is reported instead of animated.
  if (!r.features.allFinite()) throw InputError(origin_, r.method + " gave non-finite values (a damaged model?)");
  r.frame_state = ssgpdm_->frame_states(phones, &r.unseen_phone_frames);
  const MethodType* type = find_method_type(r.method);
  r.model_state.assign(labels.size(), -1);
  if (type && type->state_models)
    for (std::size_t k = 0; k < labels.size(); ++k) r.model_state[k] = ssgpdm_->fallback[r.frame_state[k]];
  r.params = to_params(r.features);
  return r;
}

SynthesisResult TalkingHeadModel::synthesize(const FeatureMatrix& audio, const std::vector<FrameLabel>& labels,
                                             const SynthesisOptions& options) const {
  return animate(paper_method(), audio, labels, options);
}

Eigen::MatrixXd TalkingHeadModel::to_params(const Eigen::MatrixXd& features) const {
  Eigen::MatrixXd params = features * visual_scale_;
  // A crafted scale can overflow finite features (found by fuzz_model_content).
  if (!params.allFinite()) throw InputError(origin_, "AAM parameters are not finite (a damaged model?)");
  return params;
}

std::vector<int> TalkingHeadModel::output_landmark_ids() const {
  if (background_landmarks_.rows() != 68) return aam_.points().indices;
  std::vector<int> ids(68);
  for (int i = 0; i < 68; ++i) ids[i] = i;
  return ids;
}

Shape TalkingHeadModel::output_landmarks(const Eigen::RowVectorXd& params, const Similarity& pose) const {
  if (background_landmarks_.rows() == 68) return landmarks68(params, pose);
  return pose.apply(aam_.shape_of(params.transpose()));
}

Shape TalkingHeadModel::landmarks68(const Eigen::RowVectorXd& params, const Similarity& pose) const {
  Shape all = Shape::Constant(68, 2, std::numeric_limits<double>::quiet_NaN());
  if (background_landmarks_.rows() == 68) {
    const Similarity& bg = background_pose_;
    const bool on_background = pose.a == bg.a && pose.b == bg.b && pose.tx == bg.tx && pose.ty == bg.ty;
    all = on_background ? background_landmarks_ : Shape(bg.inverse().then(pose).apply(background_landmarks_));
  }
  const Shape moved = pose.apply(aam_.shape_of(params.transpose()));
  const auto& ids = aam_.points().indices;
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (ids[i] >= 0 && ids[i] < 68) all.row(ids[i]) = moved.row(static_cast<Eigen::Index>(i));
  return all;
}

const Eigen::MatrixXd& TalkingHeadModel::reference_features() const { return reference_; }

Eigen::MatrixXd TalkingHeadModel::evenly_sampled(
    const std::vector<std::size_t>& sizes, Eigen::Index cols, std::size_t max_rows,
    const std::function<Eigen::RowVectorXd(std::size_t, std::size_t)>& row) {
  std::size_t total = 0;
  for (std::size_t n : sizes) total += n;
  const std::size_t n = max_rows == 0 || total <= max_rows ? total : max_rows;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(n), cols);
  std::size_t p = 0, first = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t g = k * total / n;
    while (g >= first + sizes[p]) first += sizes[p++];
    out.row(static_cast<Eigen::Index>(k)) = row(p, g - first);
  }
  return out;
}

Eigen::MatrixXd TalkingHeadModel::sample_training_frames(std::size_t max_frames) const {
  std::vector<const gp::Sgpdm*> trained;
  std::vector<std::size_t> sizes;
  for (const auto& m : ssgpdm_->models.all())
    if (m) {
      trained.push_back(&*m);
      sizes.push_back(static_cast<std::size_t>(m->size()));
    }
  return evenly_sampled(sizes, aam_.params(), max_frames, [&](std::size_t s, std::size_t r) -> Eigen::RowVectorXd {
    return trained[s]->visual_vector(static_cast<Eigen::Index>(r));
  });
}

Eigen::MatrixXd TalkingHeadModel::ground_truth(const SentenceFit& fit) const {
  Eigen::MatrixXd p = fit.params;
  if (pose_normalise_) normalise_pose(p);
  return p / visual_scale_;
}

std::optional<double> TalkingHeadModel::face_psnr_threshold() const {
  if (training_fit_psnr_.empty()) return std::nullopt;
  // The 10th percentile, not the minimum: one odd training video (s1's lgbgzp fits 8 dB below
  // the others) must not lower the bar for every input.
  const auto at = static_cast<std::size_t>(0.1 * static_cast<double>(training_fit_psnr_.size() - 1));
  return training_fit_psnr_[at] - kFaceMarginDb;
}

}  // namespace talkhead
