// Training as a user runs it: the talking head with every method the options ask for, then
// every method scored on the validation sentences with their aligned phones and with phones
// recognised from their audio, stored in the model for synthesis to choose by.
//
// Contract: as TalkingHeadModel::train. train_model(): `validation` and `recognised` hold the
// same sentences (recognised may be empty: no recognised-label scores); without validation
// sentences the model holds no scores and synthesis defaults to the paper's method.
// train_from_corpus() is the front door every client (CLI, Python, demo) trains through: it
// applies the options' one rule (resolved_train_options), prepares the splits and trains.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/task_graph.hpp"
#include "model/talking_head.hpp"
#include "frontend/utterances.hpp"
#include "pipeline/prepared_split.hpp"

namespace talkhead {

TalkingHeadModel train_model(const PreparedSplit& train, const TrainOptions& options, const Cache& cache,
                             TrainReport* report = nullptr, const PreparedSplit& validation = {},
                             const PreparedSplit& recognised = {});

struct TrainRequest {
  std::filesystem::path corpus;
  std::filesystem::path split;       // empty: every sentence of the corpus
  // Instead of corpus and split: media files (takes), each one sentence named by its stem.
  // transcripts, when given, holds one transcript file per take, in order; without it a
  // take's labels are found as a corpus keeps them (txt/NAME.txt, align/NAME.align, ...)
  // beside it, or beside its video/, audio/ or wav/ folder.
  std::vector<std::filesystem::path> files;
  std::vector<std::filesystem::path> transcripts;
  // Sentences validating the methods' settings and scoring them for synthesis to choose by.
  // Empty: held out of the training sentences by held_out_validation() unless hold_out is
  // false (then no validation, no stored scores).
  std::filesystem::path validation;
  bool hold_out = true;
  // As the user sets them: options.methods.phone_network is the networks' shared settings
  // (MethodOptions::share_network_options), options.seed every network's seed.
  TrainOptions options;
  bool paper = false;                // the paper's configuration (TrainOptions::use_paper_configuration)
  FrontEndOptions frontend;
  bool skip_bad = false;             // leave out sentences that cannot be read
  // Called with "FILE: problem" for each sentence left out, as each chunk's front end is done
  // (one call at a time, from the thread that prepared it; training may still fail); may be
  // empty.
  std::function<void(const std::string&)> skipped;
};

// Without a validation split, training holds out sentences by frontend/utterances.hpp's rule
// (kHeldOutShare of them when there are at least kMinSentencesToHoldOut) when it has that
// many files; with fewer files (long takes) it holds out utterances by the same rule, cut
// from the training takes (TrainOptions::hold_out_utterances). The positions in `names` held
// out, increasing.
std::vector<std::size_t> held_out_validation(const std::vector<std::string>& names, std::uint64_t seed);
// The names of the sentences `request` holds out (none with a validation split or without
// hold_out). Reads the corpus's listing and the split file (InputError as prepare_split).
std::vector<std::string> held_out_sentences(const TrainRequest& request);

// The sentences `request` trains on (before any is held out): its files, or the corpus' split
// (or whole corpus). InputError naming the file for a missing file or one that is not media,
// two takes of one name, a transcript count that is not the files', or an empty split.
std::vector<SentenceFiles> training_sentences(const TrainRequest& request);

// The options training runs with: the paper's configuration when asked, then the networks'
// sharing rule; validated (InputError("options", ...)).
TrainOptions resolved_train_options(const TrainRequest& request);
// The options that shape a model, as JSON (what `train --print-options` prints and Python's
// train_options() returns): the SSGPDM's, the AAM's, every network's.
nlohmann::json train_options_json(const TrainOptions& options);

// Prepares the splits (the validation split twice: aligned and recognised) and trains: the
// graph below, run on this machine's cores. The report names the sentences held out.
TalkingHeadModel train_from_corpus(const TrainRequest& request, const Cache& cache, TrainReport* report = nullptr);

// The training of a request as tasks (model/training_graph.hpp), with its front end read from
// the corpus (sentences it cannot read left out when skip_bad) and, with validation
// sentences, the tasks frontend/recognised/K and scores/METHOD that score every method. Any
// executor may run it; trained_model_of() makes the model of its results, what
// train_from_corpus() gives. Building the graph reads the corpus's listing and the split files,
// nothing else (InputError as prepare_split).
TaskGraph training_graph(const TrainRequest& request, const Cache& cache);
TalkingHeadModel trained_model_of(const std::map<std::string, std::string>& results,
                                  const std::vector<TaskTiming>& timings = {}, TrainReport* report = nullptr);
// The sentences a front-end task left out ("FILE: problem" each), given its id and result;
// none for another task.
std::vector<std::string> skipped_by(const std::string& task, const std::string& result);

}  // namespace talkhead
