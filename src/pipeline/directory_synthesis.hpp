// Synthesis of one media file into a directory, as `talkhead synth` and every other client
// make it: params.csv, landmarks.csv, video.mp4 and, when the media has video, compare.mp4,
// compare.png and params.png; then the lip-sync exports asked for (lip_sync.hpp).
//
// Contract: the directory is created; InputError naming it when it exists and is not a
// directory, and as Animator::animate otherwise; nothing half-written. Speech without exports
// is animated a piece at a time (Animator::animate_to: bounded memory for any duration);
// exports are made of the whole animation.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/animator.hpp"
#include "pipeline/lip_sync.hpp"

namespace talkhead {

struct SynthRequest {
  std::string method;          // a name or alias; empty: the model's best for the labels
  SynthesisOptions synthesis;  // the SSGPDM's settings
  FrontEndOptions frontend;    // MFCC and labelling
  ExportOptions exports;       // none by default
  bool strict_face = false;    // AnimateOptions::strict_face
  bool choose_frequency_warp = false;  // AnimateOptions::choose_frequency_warp
  ProgressHook progress;       // AnimateOptions::progress: false stops the work (Cancelled)
};

struct DirectorySynthesis {
  AnimationSummary summary;
  std::filesystem::path video;                  // video.mp4
  std::vector<std::filesystem::path> exports;   // the lip-sync files written
  // Each "FILE: problem": the media policy's trims (summary.warnings, logged as they were
  // found) and what the synthesis noticed (phones the model never saw).
  std::vector<std::string> warnings;
};

DirectorySynthesis synthesize_to_directory(const Animator& animator, const MediaSource& media,
                                           const LabelSource& labels, const SynthRequest& request,
                                           const std::filesystem::path& out);

}  // namespace talkhead
