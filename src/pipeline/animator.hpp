// The animator's path as one library call: a model loaded once, then speech in (a media
// file), a face out (parameters, landmarks, rendered frames, files), by any method. The CLI's
// `synth` and `demo`, the Python bindings and an external program are clients of this.
//
// Contract: an Animator owns its model and is immutable; animate() is const and may run
// concurrently. Bad input (unreadable media, labels that do not fit, an unknown method) throws
// InputError naming the file or "method"; a progress callback that returns false stops the
// work with Cancelled. write() writes every output atomically (nothing half-written).
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/animation.hpp"

namespace talkhead {

struct MouthRange;  // cues/mouth_controls.hpp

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

  Animation animate(const MediaSource& media, const LabelSource& labels,
                    const AnimateOptions& options = {}) const;

  // Into directory `out` (created): params.csv (AAM parameters, pose, VLMM state per frame),
  // landmarks.csv (frame, point, x, y), video.mp4 with the media's audio; when the animation
  // has the input's video also compare.mp4 (recording | synthesis), compare.png, params.png.
  // The video comes from the animation's frames, or, when it was animated without them
  // (AnimateOptions::render false), is drawn here; on the background (speech without video)
  // frames are drawn and encoded a batch at a time, so memory does not grow with duration.
  // Returns the paths written.
  std::vector<std::filesystem::path> write(const Animation& a, const MediaSource& media,
                                           const std::filesystem::path& out) const;

  // animate() then write(), for a caller that needs only the files. Speech without video is
  // animated a piece of options.piece_frames at a time, each piece's rows and frames written before the
  // next is made: the audio is read a piece at a time (once to label, once for the MFCC, once
  // into the video), and what is held for the whole line is its per-frame phones and states
  // (6 bytes a frame; while it is labelled, its cepstra: 5.2 KB a second), so memory barely
  // grows with the duration (an hour: 166 MB, docs/performance.md). The files are those
  // write() makes of animate()'s Animation, to rounding: each method is cut where it can be
  // (model/piecewise_synthesis.hpp); voice-puppetry and sgpdm-sparse are synthesised whole, the
  // rest still streamed. An input with video, or MFCC options streaming cannot give (a
  // sentence mean, a rate other than the labeller's 16 kHz), goes through animate() and write().
  AnimationSummary animate_to(const MediaSource& media, const LabelSource& labels,
                              const AnimateOptions& options, const std::filesystem::path& out) const;

 private:
  TalkingHeadModel model_;
  struct Range;  // the mouth range, computed once (animator.cpp)
  std::shared_ptr<Range> range_;  // shared: an Animator stays movable
};

}  // namespace talkhead
