// Corpus loading shared by train, eval and demo: sentences of a split, their prepared
// features and labels, and their media files in the same order.
#pragma once
#include <iostream>
#include <string>

#include "cli/frontend_options.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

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

}  // namespace talkhead::cli
