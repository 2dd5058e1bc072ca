// Lip sync for animation tools: Rhubarb-style mouth cues, OVR visemes and
// continuous mouth controls of a media file, from its phones alone or from a model's
// animation, and the files they are written to.
//
// Contract: every function covers the audio from 0 to its duration; InputError naming the
// media when it holds no speech, "export" for an unknown export name; files are written
// atomically (nothing half-written when one fails).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "cues/cue_exporter.hpp"
#include "cues/mouth_controls.hpp"
#include "pipeline/animation.hpp"

namespace talkhead {

class Animator;  // pipeline/animator.hpp

struct LipSync {
  CueTrack track;           // mouth shapes and visemes
  double seconds = 0;       // the audio's duration
  // Per video frame, from a model's animation only (empty from phones):
  Eigen::MatrixXd controls; // frames x kMouthControls, in [0, 1] over the speaker's range
  Eigen::MatrixXd arkit;    // frames x arkit_names().size()
  Eigen::MatrixXd visemes;  // frames x kOvrVisemes weights (also from phones)
};

// Cues and visemes from the media's phones (no model).
LipSync lip_sync_of_media(const MediaSource& media, const LabelSource& source,
                          const LabelerOptions& labeler = {}, const CueOptions& cues = {});

// The mouth measures (frames x kMouthMeasures) of pose-normalised AAM parameters (rows, as
// SynthesisResult::params), drawn by the model's AAM in its reference frame with the model's
// face offset: what the speech alone says, whatever video the speech came with.
Eigen::MatrixXd mouth_measures(const TalkingHeadModel& model, const Eigen::MatrixXd& params);

// The speaker's mouth range: the mouth measures of the model's reference frames
// (TalkingHeadModel::reference_features).
MouthRange speaker_mouth_range(const TalkingHeadModel& model);

// Everything from an animation by `model`: cues by cues_from_mouth on its synthesised mouth
// and phones, visemes from its phones, controls and ARKit weights over `range`.
LipSync lip_sync_of_animation(const Animation& a, const TalkingHeadModel& model, const MouthRange& range,
                              const CueOptions& cues = {});

// The same from the media's speech as `animator` synthesises it by `method` (empty: the
// model's best for the labels): no rendering, no fit of an input video. What `cues --model`
// and the service's cue formats with cues=model write.
LipSync lip_sync_following_model(const Animator& animator, const MediaSource& media, const LabelSource& labels,
                                 const std::string& method, const LabelerOptions& labeler = {},
                                 const CueOptions& cues = {}, const ProgressHook& progress = {});

// The export names: every cue format (cue_exporters()) and "mouth" (mouth.csv, mouth.json);
// "all" in a list stands for every one.
std::vector<std::string> export_names();
// Parses "tsv,json,mouth" or "all"; InputError("export", ...) listing the names otherwise.
std::vector<std::string> parse_exports(const std::string& list);

struct ExportOptions {
  std::vector<std::string> names;  // parse_exports(); empty: nothing
  CueOptions cues;
  double dat_fps = 24;             // Moho .dat frame numbers; validate(): (0, 1000]
  void validate() const;           // InputError("export", ...)
};

// Writes OUTDIR/cues<extension> per cue format and mouth.csv + mouth.json for "mouth" (which
// needs controls: InputError("export", ...) for a LipSync from phones). Returns the paths.
std::vector<std::filesystem::path> write_exports(const LipSync& sync, const ExportOptions& exports,
                                                 const MediaSource& media, const std::filesystem::path& out);

// mouth.csv's columns and rows: frame, time, the controls, viseme weights (viseme_NAME) and
// ARKit weights per frame.
std::vector<std::string> mouth_columns();
Eigen::MatrixXd mouth_table(const LipSync& sync);
// mouth.json's text: {"fps", "frames", "controls": {name: [...]}, "visemes": {...}, "arkit": {...}}.
std::string mouth_json(const LipSync& sync);

}  // namespace talkhead
