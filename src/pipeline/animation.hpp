// What an animation is: the options of a call, the animation of a whole line, and the summary
// of one written a piece at a time (pipeline/animator.hpp makes them).
//
// Contract: plain values; an Animation holds one line's frames and is independent of the
// Animator that made it.
#pragma once
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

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
  std::string method;          // empty: the model's best for the labels' origin and the voice (default_method)
  SynthesisOptions synthesis;  // the SSGPDM's algorithm settings; other methods ignore them
  FrontEndOptions frontend;    // MFCC and labelling
  bool render = true;          // rendered frames (on the input's own video when it has one)
  bool fit_input_video = true; // fit the AAM to an input video: its poses place the face, and
                               // the synthesis is scored against it
  // A video whose face fits the AAM far worse than the speaker's own videos
  // (TalkingHeadModel::face_psnr_threshold) is animated with a warning; strict: an InputError.
  bool strict_face = false;
  // A voice judged unlike the speaker's and animated from its phones has them aligned again
  // with the frequency warp at which it lies nearest the speaker's (pipeline/animator_parts.hpp;
  // off by default: measured on s1's re-voiced validation sentences only, docs/methods.md). A
  // fixed warp for every line is frontend.labeler.aligner's.
  bool choose_frequency_warp = false;
  ProgressHook progress;       // may be empty
  // Animator::animate_to: frames synthesised at a time (60 s); >= 1.
  std::size_t piece_frames = 1500;
};

struct Animation {
  std::string method;     // the method used
  std::string chosen_by;  // "--method" (asked for) or why the default was chosen
  // Without a method asked for: how far the voice lies from the speaker's
  // (TalkingHeadModel::voice_ratio; unknown for a model without a voice profile or too little speech).
  std::optional<double> voice_ratio;
  // The frequency warp the line's phones were aligned with (1: none); unset for phones not
  // aligned (recognised, or read from a .lab or .TextGrid).
  std::optional<double> frequency_warp;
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
  std::vector<std::string> warnings;     // what the media policy trimmed ("FILE: ...")
};

// What Animator::animate_to() made.
struct AnimationSummary {
  std::string method, chosen_by;  // as Animation's
  std::optional<double> voice_ratio;  // as Animation's (judged on the first piece)
  std::optional<double> frequency_warp;  // as Animation's
  LabelOrigin labels = LabelOrigin::aligned;
  std::size_t frames = 0;
  std::size_t unseen_phone_frames = 0;  // frames whose phone the model never saw
  bool in_pieces = false;               // animated a piece at a time (speech without video)
  std::optional<SentenceScore> score;   // against the input's video, when it has one
  std::optional<double> face_psnr_db;   // the AAM fit of the input's video, when it has one
  std::vector<std::filesystem::path> written;
  std::vector<std::string> warnings;    // as Animation's
};
// The summary of an animation written whole (in_pieces false).
AnimationSummary summary_of(const Animation& a, std::vector<std::filesystem::path> written);

}  // namespace talkhead
