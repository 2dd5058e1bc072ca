#include "pipeline/prepared_split.hpp"

#include <map>

#include "core/error.hpp"

namespace talkhead {

PreparedSplit prepare_split(const std::filesystem::path& dir, const std::filesystem::path& split,
                            const FrontEndOptions& options, const Cache& cache, bool skip_bad, bool recognise,
                            const Shard& shard) {
  Corpus corpus = scan_corpus(dir);
  const auto whole = split.empty() ? corpus.sentences : read_split(split, corpus);
  if (whole.empty()) throw InputError(dir.string(), "no sentences");
  std::vector<SentenceFiles> sentences;
  std::map<std::string, std::size_t> position;
  for (std::size_t i = 0; i < whole.size(); ++i)
    if (shard.holds(whole[i].name)) {
      sentences.push_back(whole[i]);
      position[whole[i].name] = i;
    }
  PreparedSplit out;
  if (sentences.empty()) return out;  // an empty shard
  if (recognise)
    for (auto& s : sentences) s.lab = s.textgrid = s.align = s.transcript = std::nullopt;
  auto report = prepare(sentences, options, cache, skip_bad);
  out.skipped = std::move(report.skipped);
  for (auto& d : report.sentences) {
    const std::size_t at = position.at(d.name);  // read_split refuses a name twice
    out.media.push_back(whole[at].media);
    out.positions.push_back(at);
    out.sentences.push_back(std::move(d));
  }
  return out;
}

}  // namespace talkhead
