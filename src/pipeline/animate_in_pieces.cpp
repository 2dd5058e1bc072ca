// Animator::animate_to: speech of any duration animated and written a piece at a time.
#include <algorithm>
#include <map>

#include "audio/mfcc_stream.hpp"
#include "core/error.hpp"
#include "core/frame_rate.hpp"
#include "core/parallel.hpp"
#include "model/piecewise_synthesis.hpp"
#include "phonetics/labeler.hpp"
#include "pipeline/animator.hpp"
#include "pipeline/animator_parts.hpp"
#include "render/render.hpp"

namespace talkhead {
namespace {

// A line's per-frame phones, interned: two bytes a frame instead of two strings.
class PhoneTrack {
 public:
  explicit PhoneTrack(const std::vector<FrameLabel>& labels) {
    std::map<std::string, std::uint16_t> index;
    ids_.reserve(labels.size());
    for (const auto& l : labels) {
      const auto [at, added] = index.emplace(l.phone, static_cast<std::uint16_t>(names_.size()));
      if (added) names_.push_back(l.phone);
      ids_.push_back(at->second);
    }
  }
  // Frames [first, last), as synthesis takes them (the words are not kept: no method reads them).
  std::vector<FrameLabel> slice(std::size_t first, std::size_t last) const {
    std::vector<FrameLabel> out;
    out.reserve(last - first);
    for (std::size_t k = first; k < last; ++k) out.push_back({names_[ids_[k]], ""});
    return out;
  }

 private:
  std::vector<std::string> names_;
  std::vector<std::uint16_t> ids_;
};

// MFCC rows of a media file's audio, read as they are asked for, in order: memory for the
// rows between the oldest still asked for and the newest, not for the track.
class MfccWindow {
 public:
  MfccWindow(const MediaSource& media, const MfccOptions& options, std::size_t frames)
      : media_(media.name()), reader_(media, options.sample_rate), stream_(options), frames_(frames),
        cols_(static_cast<std::size_t>(options.num_ceps)), piece_(16000) {}

  // Rows [first, last) (last <= frames); rows before `first` are dropped.
  FeatureMatrix rows(std::size_t first, std::size_t last) {
    if (first < begin_ || last > frames_) throw std::logic_error("MfccWindow: rows asked out of order");
    while (begin_ + held() < last && !ended_) pull();
    // The stream ends at ceil(duration / hop) rows, as many as the line's frames; Mfcc::compute
    // repeats its last row should sphinxbase give fewer, and so does this.
    while (begin_ + held() < last) values_.insert(values_.end(), values_.end() - cols_, values_.end());
    values_.erase(values_.begin(), values_.begin() + static_cast<std::ptrdiff_t>((first - begin_) * cols_));
    begin_ = first;
    FeatureMatrix m(static_cast<Eigen::Index>(last - first), static_cast<Eigen::Index>(cols_));
    std::copy_n(values_.begin(), m.size(), m.data());
    return m;
  }

 private:
  std::size_t held() const { return values_.size() / cols_; }
  void pull() {
    const std::size_t n = reader_.read(piece_.data(), piece_.size());
    FeatureMatrix got;
    try {
      got = n ? stream_.push(piece_.data(), n) : stream_.finish();
    } catch (const InputError& e) {  // the stream names no file
      throw InputError(media_, e.problem());
    }
    ended_ = n == 0;
    values_.insert(values_.end(), got.data(), got.data() + got.size());
  }

  std::string media_;
  AudioReader reader_;
  MfccStream stream_;
  std::size_t frames_, cols_;
  std::vector<float> piece_;
  std::vector<double> values_;  // rows begin_ .. begin_ + held(), row-major
  std::size_t begin_ = 0;
  bool ended_ = false;
};

}  // namespace

AnimationSummary summary_of(const Animation& a, std::vector<std::filesystem::path> written) {
  AnimationSummary s;
  s.method = a.method;
  s.chosen_by = a.chosen_by;
  s.voice_ratio = a.voice_ratio;
  s.frequency_warp = a.frequency_warp;
  s.labels = a.labels;
  s.frames = static_cast<std::size_t>(a.params.rows());
  s.unseen_phone_frames = a.synthesis.unseen_phone_frames;
  s.score = a.score;
  if (a.truth) s.face_psnr_db = a.truth->psnr_db;
  s.written = std::move(written);
  s.warnings = a.warnings;
  return s;
}

AnimationSummary Animator::animate_to(const MediaSource& media, const LabelSource& labels,
                                      const AnimateOptions& o, const std::filesystem::path& out) const {
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out))
    throw InputError(out.string(), "exists and is not a directory");
  AnimationSummary s;
  const auto& mfcc_options = o.frontend.mfcc;
  if (has_video_stream(media) || mfcc_options.cepstral_mean_norm || mfcc_options.sample_rate != 16000) {
    AnimateOptions whole = o;
    whole.render = false;  // write() draws the frames as it encodes them
    const Animation a = animate(media, labels, whole);
    return summary_of(a, write(a, media, out));
  }
  SerialBlas serial;  // as animate()
  s.in_pieces = true;
  s.labels = labels.kind == LabelSource::Kind::recognize ? LabelOrigin::recognised : LabelOrigin::aligned;
  model_.context_frames(choose_method(model_, o.method, s.labels).method);  // an unknown method fails here, before any work

  // The whole line's labels: the audio read once, the per-frame phones (and, in the
  // synthesis, the states) kept.
  report_progress(o, "labels", 0.0);
  std::optional<PhoneTrack> phones;
  std::optional<MfccWindow> mfcc;
  std::optional<PiecewiseSynthesis> synthesis;
  {
    AudioReader audio(media, 16000);
    Labeler labeler(o.frontend.labeler);
    const PhoneAlignment alignment = labeler.label(audio, labels, media.name());
    s.frames = media_frame_count(media, audio.skip_to_end());
    std::vector<FrameLabel> frame_labels_of_line = frame_labels(alignment, s.frames);
    mfcc.emplace(media, mfcc_options, s.frames);
    // The voice judged on the line's first minute, as a whole line is.
    const std::size_t judged = std::min(s.frames, TalkingHeadModel::kVoiceJudgedFrames);
    auto warped_audio = [&](double warp) {
      MfccOptions warped = mfcc_options;
      warped.frequency_warp = warp;
      return MfccWindow(media, warped, s.frames).rows(0, judged);
    };
    MethodChoice choice =
        choose_method(model_, o.method, s.labels, mfcc->rows(0, judged), frame_labels_of_line, warped_audio,
                     o.choose_frequency_warp && aligned_by_the_aligner(labels));
    frame_labels_of_line = labels_for_choice(choice, std::move(frame_labels_of_line), labels, o.frontend.labeler, media);
    phones.emplace(frame_labels_of_line);
    s.method = choice.method;
    s.chosen_by = choice.chosen_by;
    s.voice_ratio = choice.voice_ratio;
    s.frequency_warp = choice.frequency_warp;
    synthesis.emplace(model_, s.method, o.synthesis, frame_labels_of_line, [&](std::size_t first, std::size_t last) {
      return LineInputs{mfcc->rows(first, last), phones->slice(first, last)};
    });
    s.unseen_phone_frames = synthesis->unseen_phone_frames();
  }

  // Then piece by piece, as the encoder asks for frames: the synthesis (PiecewiseSynthesis
  // cuts each method where it can be cut), the tables' rows, the frames drawn a batch at a time.
  std::filesystem::create_directories(out);
  const auto& aam = model_.aam();
  const Similarity& pose = model_.background_pose();
  const std::size_t piece = std::max<std::size_t>(1, o.piece_frames);
  FrameTables tables(aam, out);
  Eigen::MatrixXd params;  // the current piece's, with the face offset, from frame `first`
  std::size_t first = 0;
  auto next_piece = [&](std::size_t a) {
    report_progress(o, "synthesis", 0.1 + 0.9 * static_cast<double>(a) / static_cast<double>(s.frames));
    const std::size_t b = std::min(s.frames, a + piece);
    params = synthesis->params(a, b).rowwise() + model_.mean_offset();
    first = a;
    for (std::size_t k = a; k < b; ++k) {
      const Eigen::RowVectorXd p = params.row(static_cast<Eigen::Index>(k - a));
      tables.add(p, pose, synthesis->states()[k], landmark_row(aam, p, pose));
    }
  };
  constexpr std::size_t kBatch = 64;  // frames drawn at a time, on every core
  std::vector<RgbImage> batch;
  std::size_t batch_first = 0;
  auto frame = [&](std::size_t k) {
    if (k >= first + static_cast<std::size_t>(params.rows())) next_piece(k);
    if (k >= batch_first + batch.size()) {
      const auto n = std::min(kBatch, first + static_cast<std::size_t>(params.rows()) - k);
      batch = render_faces(aam, params.middleRows(static_cast<Eigen::Index>(k - first), static_cast<Eigen::Index>(n)),
                           {pose}, model_.background());
      batch_first = k;
    }
    return std::move(batch[k - batch_first]);
  };
  AudioReader sound(media, 16000);
  write_mp4(out / "video.mp4", s.frames, frame, kFrameRate, &sound);
  tables.commit();
  s.written = {out / "params.csv", out / "landmarks.csv", out / "video.mp4"};
  s.warnings = media.warnings();
  report_progress(o, "done", 1.0);
  return s;
}

}  // namespace talkhead
