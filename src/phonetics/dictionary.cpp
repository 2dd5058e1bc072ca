#include "phonetics/dictionary.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "corpus/label_files.hpp"
#include "phonetics/phones.hpp"

namespace talkhead {
namespace {

constexpr std::array<const char*, 26> kLetterNames = {
    "EY", "B IY", "S IY", "D IY", "IY", "EH F", "JH IY", "EY CH", "AY", "JH EY", "K EY", "EH L", "EH M",
    "EH N", "OW", "P IY", "K Y UW", "AA R", "EH S", "T IY", "Y UW", "V IY", "D AH B AH L Y UW", "EH K S",
    "W AY", "Z IY"};


// "word(2)" -> "word"
std::string base_word(const std::string& token) {
  auto paren = token.find('(');
  if (paren != std::string::npos && paren > 0 && token.back() == ')') return token.substr(0, paren);
  return token;
}

}  // namespace

std::filesystem::path PronouncingDictionary::default_path() {
  if (const char* env = std::getenv("TALKHEAD_DICT"); env && *env) return env;
  return "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
}

PronouncingDictionary PronouncingDictionary::load(const std::filesystem::path& path) {
  PronouncingDictionary dict;
  const std::string origin = path.string();
  std::string text = read_file(path);
  std::size_t line_no = 0;
  for (const auto& line : lines_of(text)) {
    ++line_no;
    auto fields = split_ws(line);
    if (fields.empty() || fields[0].starts_with(";;;")) continue;
    if (fields.size() < 2) throw InputError(origin, "line " + std::to_string(line_no) + ": word without phones");
    Pronunciation p;
    for (std::size_t i = 1; i < fields.size() && fields[i] != "#"; ++i) {
      std::string phone = normalise_phone(fields[i]);
      if (!is_phone(phone) || phone == "SIL")
        throw InputError(origin, "line " + std::to_string(line_no) + ": '" + fields[i] + "' is not an ARPAbet phone");
      p.push_back(std::move(phone));
    }
    dict.add(base_word(fields[0]), std::move(p));
  }
  if (dict.entries_.empty()) throw InputError(origin, "no dictionary entries");
  return dict;
}

void PronouncingDictionary::add(const std::string& word, Pronunciation pronunciation) {
  auto& variants = entries_[to_lower(word)];
  if (std::find(variants.begin(), variants.end(), pronunciation) == variants.end())
    variants.push_back(std::move(pronunciation));
}

std::vector<Pronunciation> PronouncingDictionary::pronunciations(const std::string& word) const {
  const std::string w = to_lower(word);
  std::vector<Pronunciation> out;
  if (w.size() == 1 && w[0] >= 'a' && w[0] <= 'z') out.push_back(split_ws(kLetterNames[w[0] - 'a']));
  if (auto it = entries_.find(w); it != entries_.end())
    for (const auto& p : it->second)
      if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  return out;
}

}  // namespace talkhead
