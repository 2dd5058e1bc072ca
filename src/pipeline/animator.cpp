#include "pipeline/animator.hpp"

#include <fmt/format.h>
#include <mutex>
#include <thread>

#include "pipeline/animator_parts.hpp"
#include "pipeline/lip_sync.hpp"

#include "phonetics/labeler.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "render/render.hpp"
#include "core/frame_rate.hpp"

namespace talkhead {
namespace {

// The synthesis drawn over the input's own video frames, at their fitted poses.
std::vector<RgbImage> render_on_originals(const AppearanceModel& aam, const Animation& a) {
  std::vector<RgbImage> frames = a.originals;
  parallel_for(a.params.rows(),
               [&](Eigen::Index k) { aam.render(a.params.row(k).transpose(), a.poses[k], frames[k]); });
  return frames;
}

// Frames drawn on the background as the encoder asks for them, a batch at a time on every
// core: a video of any length needs memory for one batch, not for all of its frames.
class BackgroundFrames {
 public:
  BackgroundFrames(const AppearanceModel& aam, const Animation& a, const RgbImage& background)
      : aam_(aam), a_(a), background_(background) {}
  RgbImage operator()(std::size_t k) {
    if (k < first_ || k >= first_ + batch_.size()) {
      const auto n = std::min<Eigen::Index>(kBatch, a_.params.rows() - static_cast<Eigen::Index>(k));
      batch_ = render_faces(aam_, a_.params.middleRows(static_cast<Eigen::Index>(k), n), {a_.poses[0]}, background_);
      first_ = k;
    }
    return std::move(batch_[k - first_]);
  }

 private:
  static constexpr Eigen::Index kBatch = 64;
  const AppearanceModel& aam_;
  const Animation& a_;
  const RgbImage& background_;
  std::vector<RgbImage> batch_;
  std::size_t first_ = 0;
};

// A face the AAM fits far worse than the speaker's own is another person's (or the speaker's
// mirrored, recoloured, distorted): the mouth drawn on it is still the model's speaker's.
void check_face(const TalkingHeadModel& model, const SentenceFit& fit, const MediaSource& media, bool strict) {
  const auto threshold = model.face_psnr_threshold();
  if (!threshold || fit.psnr_db >= *threshold) return;
  const std::string what = fmt::format(
      "the face in its video does not look like the model's speaker (its AAM fit: {:.1f} dB PSNR; the "
      "speaker's own videos fit above {:.1f} dB)",
      fit.psnr_db, *threshold);
  if (strict) throw InputError(media.name(), what + "; refused (--strict-face)");
  media.warn(what);
}

}  // namespace

struct Animator::Range {
  std::once_flag once;
  MouthRange range;
};

Animator::Animator(TalkingHeadModel model) : model_(std::move(model)), range_(std::make_shared<Range>()) {}

Animator Animator::load(const std::filesystem::path& model) { return Animator(TalkingHeadModel::load(model)); }

Animator Animator::load(const std::filesystem::path& model, const FrontEndOptions& frontend) {
  const std::jthread warm([dictionary = frontend.labeler.dictionary] {  // joined on return
    try {
      load_media_libraries();
      shared_dictionary(dictionary);
    } catch (...) {  // first use reports it, with its own context
    }
  });
  return load(model);
}

const MouthRange& Animator::mouth_range() const {
  std::call_once(range_->once, [&] { range_->range = speaker_mouth_range(model_); });
  return range_->range;
}

Animation Animator::animate(const MediaSource& media, const LabelSource& labels,
                            const AnimateOptions& o) const {
  // One line's products are small (frames x a few hundred): BLAS threads would spend more
  // time waking and yielding than computing (152 s of speech: 16.6 s wall and 26 s of CPU
  // with them, 13.6 s and 15 s without).
  SerialBlas serial;
  Animation a;
  a.labels = labels.kind == LabelSource::Kind::recognize ? LabelOrigin::recognised : LabelOrigin::aligned;
  a.method = choose_method(model_, o.method, a.labels).method;  // an unknown name fails before any work
  report_progress(o, "labels", 0.0);
  FrontEndOptions frontend_options = o.frontend;
  frontend_options.labeler.aligner.find_unmatched = false;  // the mouth moves alike: the fast way
  FrontEnd frontend(frontend_options, Cache());
  a.input = frontend.media(media, labels);
  std::optional<Audio> audio;  // decoded again only for a voice unlike the speaker's
  auto warped_audio = [&](double warp) {
    if (!audio) audio = decode_audio(media, frontend_options.mfcc.sample_rate);
    MfccOptions warped = frontend_options.mfcc;
    warped.frequency_warp = warp;
    return Mfcc(warped).compute(*audio, std::min(a.input.frames, TalkingHeadModel::kVoiceJudgedFrames), media.name());
  };
  MethodChoice choice = choose_method(model_, o.method, a.labels, a.input.audio, a.input.labels, warped_audio,
                                       o.choose_frequency_warp && aligned_by_the_aligner(labels));
  a.input.labels = labels_for_choice(choice, std::move(a.input.labels), labels, frontend_options.labeler, media);
  a.method = choice.method;
  a.chosen_by = choice.chosen_by;
  a.voice_ratio = choice.voice_ratio;
  a.frequency_warp = choice.frequency_warp;
  report_progress(o, "synthesis", 0.3);
  a.synthesis = model_.animate(a.method, a.input.audio, a.input.labels, o.synthesis);
  const auto& aam = model_.aam();

  // Placement: the input's own video (its fitted poses and face offset) when it has one.
  if (o.fit_input_video && has_video_stream(media)) {
    report_progress(o, "fit", 0.4);
    Video v = decode_video(media, {kFrameRate, true});
    for (auto& f : v.frames) a.originals.push_back(std::move(f.image));
    // The media policy trims a video longer than its audio to their overlap (the features').
    if (a.originals.size() > static_cast<std::size_t>(a.synthesis.params.rows()))
      a.originals.resize(static_cast<std::size_t>(a.synthesis.params.rows()));
    LandmarkDetector detector;
    try {
      a.truth = fit_frames(aam, a.originals, detector, media.name());
    } catch (const NoFaceFound&) {  // speech over other pictures: animated as speech alone
      media.warn("no face found in its video: the face is drawn on the model's background");
      a.originals.clear();
    }
    if (a.originals.size() != static_cast<std::size_t>(a.synthesis.params.rows())) a.truth.reset();
    if (a.truth) check_face(model_, *a.truth, media, o.strict_face);
  }
  const Eigen::RowVectorXd offset =
      a.truth ? Eigen::RowVectorXd(a.truth->params.colwise().mean()) : model_.mean_offset();
  a.params = a.synthesis.params.rowwise() + offset;
  a.poses = a.truth ? a.truth->poses : std::vector<Similarity>{model_.background_pose()};
  if (a.truth) a.score = score(model_, *a.truth, a.synthesis.features, a.input.labels);

  const auto& set = aam.points().indices;
  a.landmark_ids.assign(set.begin(), set.end());
  a.landmarks.resize(a.params.rows(), 2 * static_cast<Eigen::Index>(set.size()));
  for (Eigen::Index k = 0; k < a.params.rows(); ++k)
    a.landmarks.row(k) = landmark_row(aam, a.params.row(k), a.poses[a.poses.size() == 1 ? 0 : k]);
  if (o.render) {
    report_progress(o, "render", 0.7);
    if (a.truth) {
      a.frames = render_on_originals(aam, a);
    } else {
      a.frames = render_faces(aam, a.params, a.poses, model_.background());
    }
  }
  a.warnings = media.warnings();
  report_progress(o, "done", 1.0);
  return a;
}

std::vector<std::filesystem::path> Animator::write(const Animation& a, const MediaSource& media,
                                                   const std::filesystem::path& out) const {
  SerialBlas serial;  // as animate()
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out))
    throw InputError(out.string(), "exists and is not a directory");
  std::filesystem::create_directories(out);
  std::vector<std::filesystem::path> written;
  const auto& aam = model_.aam();
  FrameTables tables(aam, out);  // a row at a time: an hour of frames is 90,000 rows
  for (Eigen::Index k = 0; k < a.params.rows(); ++k)
    tables.add(a.params.row(k), a.poses[a.poses.size() == 1 ? 0 : k], a.synthesis.frame_state[k], a.landmarks.row(k));
  tables.commit();
  written.push_back(out / "params.csv");
  written.push_back(out / "landmarks.csv");
  // The audio track is read as it is encoded, once per video.
  auto audio = [&] { return AudioReader(media, 16000); };
  const bool on_video = a.truth && a.originals.size() == static_cast<std::size_t>(a.params.rows());
  std::vector<RgbImage> drawn;  // frames drawn here when the animation holds none
  const std::vector<RgbImage>& frames = !a.frames.empty() ? a.frames : on_video ? (drawn = render_on_originals(aam, a)) : drawn;
  if (!frames.empty()) {
    AudioReader sound = audio();
    write_mp4(out / "video.mp4", frames.size(), [&](std::size_t k) { return frames[k]; }, kFrameRate, &sound);
  } else {
    BackgroundFrames background(aam, a, model_.background());
    AudioReader sound = audio();
    write_mp4(out / "video.mp4", static_cast<std::size_t>(a.params.rows()),
              [&](std::size_t k) { return background(k); }, kFrameRate, &sound);
  }
  written.push_back(out / "video.mp4");
  if (on_video && a.originals.size() == frames.size()) {
    std::vector<RgbImage> both;
    for (std::size_t k = 0; k < frames.size(); ++k) both.push_back(side_by_side(a.originals[k], frames[k]));
    AudioReader sound = audio();
    write_mp4(out / "compare.mp4", both.size(), [&](std::size_t k) { return both[k]; }, kFrameRate, &sound);
    write_png(out / "params.png",
              plot_series(a.synthesis.features, model_.ground_truth(*a.truth), 3, "synthesis", "ground truth"));
    write_png(out / "compare.png", both[both.size() / 2]);
    for (const char* f : {"compare.mp4", "params.png", "compare.png"}) written.push_back(out / f);
  }
  return written;
}

}  // namespace talkhead
