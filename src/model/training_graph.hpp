// The talking head's training as a task graph (core/task_graph.hpp), the one description of
// training that every executor runs: run_locally() for `talkhead train` and
// TalkingHeadModel::train, Dask through the Python module (talkhead.distributed), any other
// that can run a task given its inputs' bytes.
//
//   frontend/train/K, frontend/validation/K   labels and MFCC of sentence chunk K (cached)
//   aam                                        prototypes, markup, the appearance model (wide)
//   fits/train/K, fits/validation/K            AAM fits of chunk K (cached; wide when it is one take)
//   features                                   normalisations, background, the methods' data,
//                                              the VLMM and each state's sub-sequences
//   method/NAME                                each trained method of the registry
//   states/J                                   the SGPDMs of the states s with s % kStateBuckets == J
//   frontend/recognised/K                      validation chunk K labelled by phone recognition
//                                              (read by the scores of pipeline/training.hpp)
//   model                                      the model file's bytes, without validation scores
//
// Contract: the graph's tasks are functions of their inputs' bytes, of the files the source
// reads and of the cache (which only saves work), so every executor gives the same bytes, and
// those of the serial training this replaced (run with serial BLAS). The tasks throw what the
// training did (InputError for too few sentences, in `aam`; a start state that cannot be
// modelled or no method, in `model`). trained_model() reads the `model` result, and for its
// report `features` and every `states/J`. Chunks are training::chunk_plan's.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/cache.hpp"
#include "core/task_graph.hpp"
#include "frontend/frontend.hpp"
#include "model/talking_head.hpp"

namespace talkhead {

enum class TrainingPart { train, validation, recognised };
const char* to_string(TrainingPart part);

// Where the training sentences come from.
struct TrainingSource {
  std::size_t train = 0, validation = 0;  // sentences in each split, before any is left out
  // Each sentence's media seconds as its headers state (0 where unknown), so that a long take
  // is a chunk of its own (training::chunk_plan); empty: each counts as a short sentence.
  std::vector<double> train_seconds, validation_seconds;
  bool recognised = false;                // the validation sentences also by phone recognition
  // The recognised part labels the training sentences instead (the validation utterances are
  // held out of them: TrainOptions::hold_out_utterances).
  bool recognised_of_train = false;
  // Sentences [first, last) of a part, prepared (a bad one throws its InputError, or is left
  // out and listed in `skipped`, as the source chooses). Called from any thread.
  std::function<PreparedSplit(TrainingPart part, std::size_t first, std::size_t last)> prepare;

  // The chunks of a part's front-end and fit tasks (training::chunk_plan of its seconds; the
  // recognised part is chunked as the sentences it labels).
  std::vector<std::pair<std::size_t, std::size_t>> chunks(TrainingPart part) const;
  // The sentences' seconds of the part (the recognised part's are those of the sentences it labels).
  const std::vector<double>& seconds(TrainingPart part) const;

  // Sentences prepared already (copied).
  static TrainingSource of(const PreparedSplit& train, const PreparedSplit& validation = {},
                           const PreparedSplit& recognised = {});
};

namespace training {
constexpr std::size_t kChunk = 10;         // sentences per front-end and fit task, at most
constexpr double kChunkSeconds = 30;       // media seconds a chunk closes at (10 GRID sentences)
// A file this long is a chunk of its own, whose fit is a wide task (one take's blocks on
// every core).
inline bool is_long_take(double seconds) { return seconds >= kChunkSeconds; }
constexpr std::size_t kStateBuckets = 16;  // state-model tasks
// The id of chunk `k` of `stage` ("frontend" or "fits") for a part: "frontend/train/3".
std::string chunk_id(const std::string& stage, TrainingPart part, std::size_t k);
// Consecutive sentences [first, last) per chunk, in order, covering all `sentences`: a chunk
// closes at kChunk sentences or once its media reach kChunkSeconds (`seconds`, one per
// sentence, or empty: by count alone), and a sentence of kChunkSeconds or more is a chunk of
// its own. Why: a fit task runs on one core, and ten one-minute
// takes in one task were most of a training's critical path.
std::vector<std::pair<std::size_t, std::size_t>> chunk_plan(std::size_t sentences, const std::vector<double>& seconds);
// The methods a model trained with `options` holds, in its order (the SSGPDM's first).
std::vector<std::string> methods_of(const TrainOptions& options);
}  // namespace training

// Every task up to "model". `cache` holds the front end's and the fits' results.
TaskGraph training_graph(const TrainingSource& source, const TrainOptions& options, const Cache& cache);

// The model of a graph's results, without validation scores; `report`, if given, receives the
// training's counts and each stage's seconds from `timings` (may be empty).
TalkingHeadModel trained_model(const std::map<std::string, std::string>& results,
                               const std::vector<TaskTiming>& timings = {}, TrainReport* report = nullptr);

// The sentences of a part's front-end chunks, in order (what a scoring task reads).
PreparedSplit prepared_part(const std::map<std::string, std::string>& results, TrainingPart part);
PreparedSplit prepared_part(const TaskInputs& inputs, TrainingPart part, std::size_t chunks);
// The fits of a part's fit chunks, one per sentence of prepared_part(), trimmed to its frames.
std::vector<SentenceFit> fitted_part(const TaskInputs& inputs, TrainingPart part, std::size_t chunks);

}  // namespace talkhead
