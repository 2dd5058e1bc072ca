// Corpus loading shared by train, eval and demo: sentences of a split, their prepared
// features and labels, and their media files in the same order.
#pragma once
#include <iostream>
#include <string>

#include "cli/frontend_options.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "model/evaluate.hpp"
#include "pipeline/animator.hpp"
#include <nlohmann/json.hpp>

namespace talkhead::cli {

struct PreparedCorpus {
  std::vector<SentenceData> sentences;
  std::vector<std::filesystem::path> media;
};

// recognize: label every sentence by phone recognition, ignoring its label files.
inline PreparedCorpus prepare_corpus(const std::string& dir, const std::string& split, const FrontEndArgs& args,
                                     bool recognize = false) {
  Corpus corpus = scan_corpus(dir);
  auto sentences = split.empty() ? corpus.sentences : read_split(split, corpus);
  if (sentences.empty()) throw InputError(dir, "no sentences");
  if (recognize)
    for (auto& s : sentences) s.lab = s.textgrid = s.align = s.transcript = std::nullopt;
  auto report = prepare(sentences, args.options(), args.cache(), args.skip_bad);
  for (const auto& s : report.skipped) std::cerr << "talkhead: skipped: " << s << "\n";
  PreparedCorpus out;
  for (auto& d : report.sentences) {
    for (const auto& s : sentences)
      if (s.name == d.name) out.media.push_back(s.media);
    out.sentences.push_back(std::move(d));
  }
  return out;
}

// Synthesis of one media file into `out` by `method` (empty: the model's best for the kind of
// labels `source` gives): params.csv, landmarks.csv, video.mp4 and, when the media has video,
// compare.mp4, compare.png and params.png. Returns a JSON summary naming the method.
nlohmann::json synthesize_to_directory(const Animator& animator, const std::filesystem::path& media,
                                       const LabelSource& source, const std::string& method,
                                       const SynthesisOptions& options,
                                       const std::filesystem::path& out, const FrontEndArgs& args);

// The model's stored validation ACC per method and label kind, and the defaults they choose.
void print_method_scores(std::ostream& out, const TalkingHeadModel& model);

// The Table 1 text table.
void print_evaluation(const Evaluation& e, bool recognized);

}  // namespace talkhead::cli
