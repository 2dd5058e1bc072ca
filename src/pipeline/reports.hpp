// The JSON every client prints or returns, in one vocabulary: label kinds are "aligned"
// (a transcript or a label file) or "recognised" (phone recognition); methods by their
// registry names. `talkhead synth`, `eval --json`, `methods --json`, Python and any service
// use these, so their fields agree.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/shard.hpp"
#include "eval/evaluate.hpp"
#include "frontend/coverage.hpp"
#include "frontend/frontend.hpp"
#include "pipeline/directory_synthesis.hpp"
#include "pipeline/stream.hpp"

namespace talkhead {

// {"frames", "method", "method_chosen_by", "labels", "unseen_phone_frames", "video",
//  "exports"?, "mse"?, "cc"?, "lip_rmse_px"?, "compare"?} (the scores when the media had video).
// Lip measures as every JSON output gives them: opening_cc, opening_cc_speech, width_cc,
// lmd_px, null where unknown.
nlohmann::json lips_json(const LipScore& lips);

nlohmann::json synthesis_json(const DirectorySynthesis& d, const std::filesystem::path& out);

// {"sentences", "labels", "methods": [{"name", "amse", "amse_sd", "acc", "acc_sd", "nmse",
//  "lip_rmse_px", "acc_speech", "acc_silence", "acc_by_param", "synthesis_s_per_sentence",
//  "per_sentence"?}]}. With the sentences' names and their places in the whole split, each
// method also lists "per_sentence": [{"name", "position", "mse", "cc", "nmse", "lip_rmse_px",
// "cc_by_param", "cc_speech", "cc_silence" (null where undefined), "seconds"}], exact (every
// double as it round-trips), so that merge_evaluations() of shards gives one run's table.
nlohmann::json evaluation_json(const Evaluation& e, LabelOrigin labels, const std::vector<std::string>& names = {},
                               const std::vector<std::size_t>& positions = {});

// `eval --json` of a prepared corpus split or shard of it (`data`; empty: an empty
// evaluation): evaluation_json() of evaluate() with the sentences' names and places, and
// "corpus", "split" and (for part of the split) "shard", which merge_evaluations() checks.
nlohmann::json evaluate_split_json(const std::vector<const TalkingHeadModel*>& models, const PreparedSplit& data,
                                   const std::vector<std::string>& methods, const SynthesisOptions& options,
                                   const Cache& cache, LabelOrigin labels, const std::string& corpus,
                                   const std::string& split, const Shard& shard);

// Evaluations of disjoint shards of one split (evaluation_json with per-sentence scores, each
// with the file it came from) as the one evaluation of them all: sentences in the order of
// their places in the split, so the means are bit for bit those of one run. InputError naming
// the file for one without per-sentence scores, other methods, labels, corpus or split than
// the others', methods scoring different sentences, a sentence or shard another file has too,
// or a shard of the split missing (the files' "shard" I/N: every I of one N, once).
struct MergedEvaluation {
  Evaluation evaluation;
  LabelOrigin labels = LabelOrigin::aligned;
  std::vector<std::string> names;
  std::vector<std::size_t> positions;
};
MergedEvaluation merge_evaluations(const std::vector<std::pair<std::string, nlohmann::json>>& files);

// {"methods": [names], "types": [{"name", "aliases", "summary", "reads_audio", "reads_phones",
//  "settings", "context_frames"}], "default_aligned", "default_recognised", "validation":
//  [{"method", "labels", "acc", "amse", "sentences"}], "built_with": {library: version} (what the
//  training recorded, model/versions.hpp; empty before model file version 10)}.
nlohmann::json methods_json(const TalkingHeadModel& model);

// What a training did and cost (`train --json`): {"sentences", "frames", "states",
// "trained_states", "seconds", "stages": {"aam_and_fits", "state_models", "validation_scores"}
// (seconds), "methods": [{"name", "seconds"?, "settings"}] (every method the model holds; the
// SSGPDM's share the state models' seconds, listed in stages), "default_aligned",
// "default_recognised", "validation": [{"method", "labels", "acc", "amse", "sentences"}],
// "coverage" (coverage_json), "files": [{"name", "seconds", "speech_seconds", "unmatched_seconds",
// "warning"}] (each
// training file's speech; "warning" as frontend/coverage.hpp's file_speech_warning, "" if none),
// "tasks": [{"id", "inputs", "start", "seconds", "bytes"}] (the training graph's, as they ran),
// "critical_path": {"seconds", "tasks"}}.
nlohmann::json training_json(const TrainReport& report, const TalkingHeadModel& model);

// {"minutes", "speech_minutes", "phones", "phones_missing", "visemes", "warning"} ("" when
// there is enough data: frontend/coverage.hpp), as `train --json` and `corpus info --speech`
// give it.
nlohmann::json coverage_json(const DataCoverage& coverage);

// What prepared sentences hold to train on (`corpus info --speech --json`): {"coverage":
// coverage_json, "utterances" (training's count), "files": [{"name", "frames", "speech_seconds",
// "unmatched_seconds", "warning", "utterances": [{"first", "frames", "unmatched"}]}]} (the cuts
// of frontend/utterances.hpp, one span for a file kept whole; "unmatched": left out of
// training for its unmatched speech, and not counted).
nlohmann::json speech_json(const std::vector<SentenceData>& sentences);

// One live frame as `talkhead stream` prints it, on one line without its newline:
// {"frame", "t", "latency_ms", "params": [...], "landmarks": [[x, y], ...], "cue"}, then
// "processing_ms" when given (the service's measured time to decide the frame).
std::string stream_frame_json(const StreamFrame& f, std::optional<double> processing_ms = std::nullopt);

// Every row of the registry (methods/registry.hpp): [{"name", "aliases", "summary",
// "reads_audio", "reads_phones", "state_models"}].
nlohmann::json method_types_json();

}  // namespace talkhead
