// The animator's path as one library call (issue 18): a model loaded once, then speech in
// (a media file), a face out (parameters, landmarks, rendered frames, files), by any method.
// The CLI's `synth` and `demo`, and the Python bindings, are clients of this.
//
// Contract: an Animator owns its model and is immutable; animate() is const and may run
// concurrently. Bad input (unreadable media, labels that do not fit, an unknown method) throws
// InputError naming the file or "method"; a progress callback that returns false stops the
// work with Cancelled. write() writes every output atomically (nothing half-written).
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cues/mouth_controls.hpp"
#include "media/media.hpp"
#include "eval/evaluate.hpp"
#include "model/talking_head.hpp"

namespace talkhead {

// Thrown when a progress callback asks to stop.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

// Called at each stage ("labels", "synthesis", "fit", "render") with the fraction of the whole
// call done; return false to stop.
using ProgressHook = std::function<bool(const std::string& stage, double fraction)>;

struct AnimateOptions {
  std::string method;          // empty: the model's best for the labels' origin (default_method)
  SynthesisOptions synthesis;  // the SSGPDM's algorithm settings; other methods ignore them
  FrontEndOptions frontend;    // MFCC and labelling
  bool render = true;          // rendered frames (on the input's own video when it has one)
  bool fit_input_video = true; // fit the AAM to an input video: its poses place the face, and
                               // the synthesis is scored against it
  ProgressHook progress;       // may be empty
  // Animator::animate_to: frames synthesised at a time (60 s); >= 1.
  std::size_t piece_frames = 1500;
};

struct Animation {
  std::string method;     // the method used
  std::string chosen_by;  // "--method" (asked for) or why the default was chosen
  LabelOrigin labels = LabelOrigin::aligned;
  SentenceData input;     // the media's features and per-frame labels
  SynthesisResult synthesis;
  Eigen::MatrixXd params;          // frames x P: AAM parameters with the face offset added
  std::vector<Similarity> poses;   // per frame (input video) or one for every frame (background)
  Eigen::MatrixXd landmarks;       // frames x points x (x, y) flattened: frames x 2*points
  std::vector<int> landmark_ids;   // the dlib number of each landmark column pair
  std::vector<RgbImage> frames;    // rendered (when asked)
  std::vector<RgbImage> originals; // the input's video frames (when it has video)
  std::optional<SentenceFit> truth;      // the AAM fit of the input video
  std::optional<SentenceScore> score;    // synthesis against that fit
};

// What Animator::animate_to() made.
struct AnimationSummary {
  std::string method, chosen_by;  // as Animation's
  LabelOrigin labels = LabelOrigin::aligned;
  std::size_t frames = 0;
  std::size_t unseen_phone_frames = 0;  // frames whose phone the model never saw
  bool in_pieces = false;               // animated a piece at a time (speech without video)
  std::optional<SentenceScore> score;   // against the input's video, when it has one
  std::vector<std::filesystem::path> written;
};
// The summary of an animation written whole (in_pieces false).
AnimationSummary summary_of(const Animation& a, std::vector<std::filesystem::path> written);

class Animator {
 public:
  explicit Animator(TalkingHeadModel model);
  // The model file; InputError naming it when it cannot be read.
  static Animator load(const std::filesystem::path& model);
  // The same; meanwhile, on a second thread, what a first line needs before any work of its
  // own: the pronouncing dictionary of `frontend` and FFmpeg's libraries, so one line waits
  // for the slower of the two, not their sum. A failure there is left for first use to report.
  static Animator load(const std::filesystem::path& model, const FrontEndOptions& frontend);

  const TalkingHeadModel& model() const { return model_; }
  // The model's methods (TalkingHeadModel::methods()).
  std::vector<std::string> methods() const { return model_.methods(); }
  // The speaker's mouth range (lip_sync.hpp's speaker_mouth_range), computed once, on first
  // use: every lip sync of this animator's animations is measured against it.
  const MouthRange& mouth_range() const;

  Animation animate(const std::filesystem::path& media, const LabelSource& labels,
                    const AnimateOptions& options = {}) const;

  // Into directory `out` (created): params.csv (AAM parameters, pose, VLMM state per frame),
  // landmarks.csv (frame, point, x, y), video.mp4 with the media's audio; when the animation
  // has the input's video also compare.mp4 (recording | synthesis), compare.png, params.png.
  // The video comes from the animation's frames, or, when it was animated without them
  // (AnimateOptions::render false), is drawn here; on the background (speech without video)
  // frames are drawn and encoded a batch at a time, so memory does not grow with duration.
  // Returns the paths written.
  std::vector<std::filesystem::path> write(const Animation& a, const std::filesystem::path& media,
                                           const std::filesystem::path& out) const;

  // animate() then write(), for a caller that needs only the files. Speech without video is
  // animated a piece of options.piece_frames at a time, each piece's rows and frames written before the
  // next is made: the audio is read a piece at a time (once to label, once for the MFCC, once
  // into the video), and what is held for the whole line is its per-frame phones and states
  // (6 bytes a frame; while it is labelled, its cepstra: 5.2 KB a second), so memory barely
  // grows with the duration (an hour: 166 MB, README). The files are those
  // write() makes of animate()'s Animation, to rounding: each method is cut where it can be
  // (model/piecewise_synthesis.hpp); voice-puppetry and sgpdm-sparse are synthesised whole, the
  // rest still streamed. An input with video, or MFCC options streaming cannot give (a
  // sentence mean, a rate other than the labeller's 16 kHz), goes through animate() and write().
  AnimationSummary animate_to(const std::filesystem::path& media, const LabelSource& labels,
                              const AnimateOptions& options, const std::filesystem::path& out) const;

 private:
  TalkingHeadModel model_;
  struct Range {
    std::once_flag once;
    MouthRange range;
  };
  std::shared_ptr<Range> range_ = std::make_shared<Range>();  // shared: an Animator stays movable
};

}  // namespace talkhead
