#include "corpus/corpus.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {
namespace fs = std::filesystem;

bool is_media_extension(const std::string& ext) {
  static const std::set<std::string> kExt = {".mpg", ".mpeg", ".mp4", ".avi", ".mov", ".mkv", ".webm",
                                             ".flv", ".wav", ".flac", ".ogg", ".mp3", ".m4a", ".aac"};
  return kExt.count(to_lower(ext)) > 0;
}

const SentenceFiles* Corpus::find(const std::string& name) const {
  auto it = std::lower_bound(sentences.begin(), sentences.end(), name,
                             [](const SentenceFiles& s, const std::string& n) { return s.name < n; });
  return it != sentences.end() && it->name == name ? &*it : nullptr;
}

namespace {

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

Corpus scan_corpus(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError(dir.string(), "no such corpus directory");
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "not a directory");
  Corpus corpus;
  corpus.root = dir;
  std::map<std::string, SentenceFiles> by_name;
  // Video is preferred over audio-only files of the same name: the order below decides.
  for (const char* sub : {"video", ".", "audio", "wav"})
    for (auto& p : files_in(dir / sub))
      if (is_media_extension(p.extension().string()) && !by_name.count(p.stem().string()))
        by_name[p.stem().string()] = SentenceFiles{p.stem().string(), p, {}, {}, {}, {}};

  auto attach = [&](const fs::path& sub, const std::string& ext, auto member) {
    for (auto& p : files_in(sub)) {
      if (p.extension() != ext) continue;
      auto it = by_name.find(p.stem().string());
      if (it == by_name.end()) {
        corpus.orphan_labels.push_back(p);
        continue;
      }
      it->second.*member = p;
    }
  };
  attach(dir / "align", ".align", &SentenceFiles::align);
  attach(dir / "lab", ".lab", &SentenceFiles::lab);
  attach(dir / "textgrid", ".TextGrid", &SentenceFiles::textgrid);
  attach(dir, ".TextGrid", &SentenceFiles::textgrid);
  attach(dir / "txt", ".txt", &SentenceFiles::transcript);

  if (by_name.empty()) throw InputError(dir.string(), "holds no media files (looked in ., video/, audio/, wav/)");
  for (auto& [name, s] : by_name) corpus.sentences.push_back(std::move(s));
  return corpus;
}

std::vector<SentenceFiles> read_split(const fs::path& split, const Corpus& corpus) {
  const std::string file = split.string();
  std::string text = read_file(split);
  if (!is_valid_utf8(text)) throw InputError(file, "not UTF-8 text");
  std::vector<SentenceFiles> out;
  std::set<std::string> seen;
  auto lines = lines_of(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string name = trim(lines[i].substr(0, lines[i].find('#')));
    if (name.empty()) continue;
    const SentenceFiles* s = corpus.find(name);
    const std::string where = "line " + std::to_string(i + 1) + ": ";
    if (!s) throw InputError(file, where + "sentence '" + name + "' is not in corpus " + corpus.root.string());
    if (!seen.insert(name).second) throw InputError(file, where + "sentence '" + name + "' is listed twice");
    out.push_back(*s);
  }
  if (out.empty()) throw InputError(file, "split lists no sentences");
  return out;
}

}  // namespace talkhead
