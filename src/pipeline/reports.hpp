// The JSON every client prints or returns, in one vocabulary: label kinds are "aligned"
// (a transcript or a label file) or "recognised" (phone recognition); methods by their
// registry names. `talkhead synth`, `eval --json`, `methods --json`, Python and any service
// use these, so their fields agree.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "eval/evaluate.hpp"
#include "pipeline/directory_synthesis.hpp"
#include "pipeline/stream.hpp"

namespace talkhead {

// {"frames", "method", "method_chosen_by", "labels", "unseen_phone_frames", "video",
//  "exports"?, "mse"?, "cc"?, "lip_rmse_px"?, "compare"?} (the scores when the media had video).
nlohmann::json synthesis_json(const DirectorySynthesis& d, const std::filesystem::path& out);

// {"sentences", "labels", "methods": [{"name", "amse", "amse_sd", "acc", "acc_sd", "nmse",
//  "lip_rmse_px", "acc_speech", "acc_silence", "acc_by_param", "synthesis_s_per_sentence"}]}.
nlohmann::json evaluation_json(const Evaluation& e, LabelOrigin labels);

// {"methods": [names], "types": [{"name", "aliases", "summary", "reads_audio", "reads_phones",
//  "settings", "context_frames"}], "default_aligned", "default_recognised", "validation":
//  [{"method", "labels", "acc", "amse", "sentences"}]}.
nlohmann::json methods_json(const TalkingHeadModel& model);

// One live frame as `talkhead stream` prints it, on one line without its newline:
// {"frame", "t", "latency_ms", "params": [...], "landmarks": [[x, y], ...], "cue"}, then
// "processing_ms" when given (the service's measured time to decide the frame).
std::string stream_frame_json(const StreamFrame& f, std::optional<double> processing_ms = std::nullopt);

// Every row of the registry (methods/registry.hpp): [{"name", "aliases", "summary",
// "reads_audio", "reads_phones", "state_models"}].
nlohmann::json method_types_json();

}  // namespace talkhead
