#include "pipeline/animator_parts.hpp"

#include <algorithm>
#include <iterator>

#include <fmt/format.h>

#include "core/error.hpp"
#include "phonetics/labeler.hpp"
#include "pipeline/params_csv.hpp"

namespace talkhead {

void report_progress(const AnimateOptions& o, const std::string& stage, double fraction) {
  if (o.progress && !o.progress(stage, fraction)) throw Cancelled();
}

MethodChoice choose_method(const TalkingHeadModel& model, const std::string& asked, LabelOrigin origin) {
  // A name or an alias; an unknown one is InputError("method", ...), listing the model's methods.
  if (!asked.empty()) return {model.method(asked).name(), "--method", std::nullopt, std::nullopt};
  const std::string why = !model.method_scores().empty()
                              ? std::string("best validation ACC with ") + to_string(origin) + " labels"
                          : model.has_state_models()
                              ? std::string("the paper's method (the model holds no validation scores)")
                              : std::string("the model's first method (it holds no validation scores, nor the SSGPDM)");
  return {model.default_method(origin), why, std::nullopt, std::nullopt};
}

namespace {

// Of 1 and kAlignmentWarps, the warp at which the voice lies nearest the speaker's (ratio at 1:
// `unwarped`); ties keep the earlier, so 1 unless another is nearer.
double nearest_voice_warp(const TalkingHeadModel& model, double unwarped, const std::vector<FrameLabel>& labels,
                          const WarpedAudio& judged_audio_at) {
  double best = 1.0, nearest = unwarped;
  for (const double warp : kAlignmentWarps) {
    const std::optional<double> ratio = model.voice_ratio(judged_audio_at(warp), labels);
    if (ratio && *ratio < nearest) {
      best = warp;
      nearest = *ratio;
    }
  }
  return best;
}

}  // namespace

MethodChoice choose_method(const TalkingHeadModel& model, const std::string& asked, LabelOrigin origin,
                           const FeatureMatrix& audio, const std::vector<FrameLabel>& labels,
                           const WarpedAudio& judged_audio_at, bool choose_warp) {
  MethodChoice choice = choose_method(model, asked, origin);
  if (!asked.empty() || origin != LabelOrigin::aligned) return choice;
  choice.voice_ratio = model.voice_ratio(audio, labels);
  const VoiceProfile& voice = model.voice_profile();
  if (!choice.voice_ratio || !voice.is_foreign(*choice.voice_ratio)) return choice;
  const std::string method = model.default_method(origin, true);
  const MethodType* type = find_method_type(method);
  if (!type || !hears_no_voice(*type)) return choice;  // the model holds no such method with a score
  const std::optional<double> warp =
      choose_warp ? std::optional(nearest_voice_warp(model, *choice.voice_ratio, labels, judged_audio_at)) : std::nullopt;
  return {method,
          fmt::format("best validation ACC of the methods that hear no voice: the voice lies {:.2f} times as far "
                      "from the speaker's as the speaker's own unseen speech (foreign above {:.2f}){}",
                      *choice.voice_ratio, voice.foreign_above(),
                      !warp || *warp == 1.0
                          ? std::string()
                          : fmt::format("; its phones aligned with the frequency warp {:.2f}", *warp)),
          choice.voice_ratio, warp};
}

std::vector<FrameLabel> labels_for_choice(MethodChoice& choice, std::vector<FrameLabel> labels,
                                          const LabelSource& source, const LabelerOptions& first,
                                          const MediaSource& media) {
  if (!aligned_by_the_aligner(source)) return labels;  // read or recognised: no warp to report
  if (!choice.frequency_warp || *choice.frequency_warp == first.aligner.frequency_warp) {
    choice.frequency_warp = first.aligner.frequency_warp;
    return labels;
  }
  LabelerOptions warped = first;  // as the line's first alignment, but for the warp
  warped.aligner.frequency_warp = *choice.frequency_warp;
  try {
    AudioReader reader(media, 16000);
    return frame_labels(Labeler(warped).label(reader, source, media.name()), labels.size());
  } catch (const InputError& e) {
    media.warn(fmt::format("its phones could not be aligned with the frequency warp {:.2f} ({}): aligned without",
                           *choice.frequency_warp, e.problem()));
    choice.frequency_warp = first.aligner.frequency_warp;
    choice.chosen_by += " (that alignment failed: its phones as first aligned)";
    return labels;
  }
}

Eigen::RowVectorXd landmark_row(const AppearanceModel& aam, const Eigen::RowVectorXd& params, const Similarity& pose) {
  const Shape s = pose.apply(aam.shape_of(params.transpose()));
  Eigen::RowVectorXd out(2 * s.rows());
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    out(2 * i) = s(i, 0);
    out(2 * i + 1) = s(i, 1);
  }
  return out;
}

FrameTables::FrameTables(const AppearanceModel& aam, const std::filesystem::path& out_dir)
    : ids_(aam.points().indices),
      params_(out_dir / "params.csv", params_columns(aam, "state"), true),
      landmarks_(out_dir / "landmarks.csv", {"frame", "point", "x", "y"}),
      row_(static_cast<std::size_t>(aam.params() + 5)) {}

void FrameTables::add(const Eigen::RowVectorXd& params, const Similarity& pose, int state,
                      const Eigen::RowVectorXd& landmarks) {
  const auto P = static_cast<std::size_t>(params.size());
  Eigen::Map<Eigen::RowVectorXd>(row_.data(), params.size()) = params;
  const double tail[] = {pose.a, pose.b, pose.tx, pose.ty, static_cast<double>(state)};
  std::copy(std::begin(tail), std::end(tail), row_.begin() + static_cast<std::ptrdiff_t>(P));
  params_.row(row_.data(), P + 5);
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(2 * i);
    landmarks_.row({static_cast<double>(frame_), static_cast<double>(ids_[i]), landmarks(c), landmarks(c + 1)});
  }
  ++frame_;
}

void FrameTables::commit() {
  params_.commit();
  landmarks_.commit();
}

}  // namespace talkhead
