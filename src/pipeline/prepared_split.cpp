#include "pipeline/prepared_split.hpp"

#include "core/error.hpp"

namespace talkhead {

PreparedSplit prepare_split(const std::filesystem::path& dir, const std::filesystem::path& split,
                            const FrontEndOptions& options, const Cache& cache, bool skip_bad, bool recognise) {
  Corpus corpus = scan_corpus(dir);
  auto sentences = split.empty() ? corpus.sentences : read_split(split, corpus);
  if (sentences.empty()) throw InputError(dir.string(), "no sentences");
  if (recognise)
    for (auto& s : sentences) s.lab = s.textgrid = s.align = s.transcript = std::nullopt;
  auto report = prepare(sentences, options, cache, skip_bad);
  PreparedSplit out;
  out.skipped = std::move(report.skipped);
  for (auto& d : report.sentences) {
    for (const auto& s : sentences)
      if (s.name == d.name) out.media.push_back(s.media);
    out.sentences.push_back(std::move(d));
  }
  return out;
}

}  // namespace talkhead
