// Corpus loading shared by train, eval and demo: sentences of a split, their prepared
// features and labels, and their media files in the same order.
#pragma once
#include <iostream>
#include <string>

#include "cli/frontend_options.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "eval/evaluate.hpp"
#include "pipeline/animator.hpp"
#include "pipeline/lip_sync.hpp"
#include "pipeline/prepared_split.hpp"
#include "pipeline/training.hpp"
#include <nlohmann/json.hpp>

namespace talkhead::cli {

using PreparedCorpus = PreparedSplit;

// prepare_split with the command's front-end options, listing skipped sentences on stderr.
inline PreparedCorpus prepare_corpus(const std::string& dir, const std::string& split, const FrontEndArgs& args,
                                     bool recognize = false) {
  PreparedCorpus out = prepare_split(dir, split, args.options(), args.cache(), args.skip_bad, recognize);
  for (const auto& s : out.skipped) std::cerr << "talkhead: skipped: " << s << "\n";
  return out;
}

// Synthesis of one media file into `out` by `method` (empty: the model's best for the kind of
// labels `source` gives): params.csv, landmarks.csv, video.mp4 and, when the media has video,
// compare.mp4, compare.png and params.png; then the lip-sync exports asked for (lip_sync.hpp).
// Returns a JSON summary naming the method and the files.
nlohmann::json synthesize_to_directory(const Animator& animator, const std::filesystem::path& media,
                                       const LabelSource& source, const std::string& method,
                                       const SynthesisOptions& options,
                                       const std::filesystem::path& out, const FrontEndArgs& args,
                                       const ExportOptions& exports = {});

// The model's stored validation ACC per method and label kind, and the defaults they choose.
void print_method_scores(std::ostream& out, const TalkingHeadModel& model);

// The Table 1 text table.
void print_evaluation(const Evaluation& e, bool recognized);

}  // namespace talkhead::cli
