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
std::string_view base_word(std::string_view token) {
  auto paren = token.find('(');
  if (paren != std::string_view::npos && paren > 0 && token.back() == ')') return token.substr(0, paren);
  return token;
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The whitespace-separated tokens of a line, as views into it.
void tokens_of(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && is_blank(line[i])) ++i;
    if (i == line.size()) return;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    out.push_back(line.substr(start, i - start));
  }
}

// phone_set() index of a CMUdict phone token (stress digits dropped, any case), or -1 for
// anything else, silence included. Phones are one or two letters: a table by letter pair.
int phone_index(std::string_view token) {
  static const auto table = [] {
    std::array<std::int8_t, 27 * 27> t;
    t.fill(-1);
    const auto set = phone_set();
    for (std::size_t i = 0; i + 1 < set.size(); ++i)  // SIL, last, is not a dictionary phone
      t[(set[i][0] - 'A' + 1) * 27 + (set[i].size() > 1 ? set[i][1] - 'A' + 1 : 0)] = static_cast<std::int8_t>(i);
    return t;
  }();
  int letters[2] = {0, 0}, n = 0;
  for (unsigned char c : token) {
    if (std::isdigit(c)) continue;
    const int upper = std::toupper(c);
    if (n == 2 || upper < 'A' || upper > 'Z') return -1;
    letters[n++] = upper - 'A' + 1;
  }
  return n == 0 ? -1 : table[letters[0] * 27 + letters[1]];
}

}  // namespace

std::filesystem::path PronouncingDictionary::default_path() {
  if (const char* env = std::getenv("TALKHEAD_DICT"); env && *env) return env;
  return "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
}

PronouncingDictionary PronouncingDictionary::load(const std::filesystem::path& path) {
  PronouncingDictionary dict;
  const std::string origin = path.string();
  const std::string text = read_file(path);
  std::vector<std::string_view> fields;
  std::size_t line_no = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    tokens_of(line, fields);
    if (fields.empty() || fields[0].starts_with(";;;")) continue;
    if (fields.size() < 2) throw InputError(origin, "line " + std::to_string(line_no) + ": word without phones");
    Entry e;
    e.phones = static_cast<std::uint32_t>(dict.phones_.size());
    for (std::size_t i = 1; i < fields.size() && fields[i] != "#"; ++i) {
      const int phone = phone_index(fields[i]);
      if (phone < 0)
        throw InputError(origin, "line " + std::to_string(line_no) + ": '" + std::string(fields[i]) +
                                     "' is not an ARPAbet phone");
      dict.phones_.push_back(static_cast<std::uint8_t>(phone));
    }
    e.phone_count = static_cast<std::uint32_t>(dict.phones_.size() - e.phones);
    const std::string word = to_lower(std::string(base_word(fields[0])));
    e.word = static_cast<std::uint32_t>(dict.words_.size());
    e.word_size = static_cast<std::uint32_t>(word.size());
    dict.words_ += word;
    dict.entries_.push_back(e);
  }
  if (dict.entries_.empty()) throw InputError(origin, "no dictionary entries");
  std::stable_sort(dict.entries_.begin(), dict.entries_.end(),
                   [&](const Entry& a, const Entry& b) { return dict.word_of(a) < dict.word_of(b); });
  for (std::size_t i = 0; i < dict.entries_.size(); ++i)
    dict.file_words_ += i == 0 || dict.word_of(dict.entries_[i]) != dict.word_of(dict.entries_[i - 1]);
  return dict;
}

void PronouncingDictionary::add(const std::string& word, Pronunciation pronunciation) {
  auto& variants = added_[to_lower(word)];
  if (std::find(variants.begin(), variants.end(), pronunciation) == variants.end())
    variants.push_back(std::move(pronunciation));
}

std::vector<Pronunciation> PronouncingDictionary::pronunciations(const std::string& word) const {
  const std::string w = to_lower(word);
  std::vector<Pronunciation> out;
  auto keep = [&](Pronunciation p) {
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(std::move(p));
  };
  if (w.size() == 1 && w[0] >= 'a' && w[0] <= 'z') keep(split_ws(kLetterNames[w[0] - 'a']));
  const auto set = phone_set();
  for (auto e = first_entry(w); e != entries_.end() && word_of(*e) == w; ++e) {
    Pronunciation p;
    for (std::uint32_t i = 0; i < e->phone_count; ++i) p.emplace_back(set[phones_[e->phones + i]]);
    keep(std::move(p));
  }
  if (auto it = added_.find(w); it != added_.end())
    for (const auto& p : it->second) keep(p);
  return out;
}

std::vector<PronouncingDictionary::Entry>::const_iterator PronouncingDictionary::first_entry(std::string_view word) const {
  return std::lower_bound(entries_.begin(), entries_.end(), word,
                          [&](const Entry& e, std::string_view w) { return word_of(e) < w; });
}

std::size_t PronouncingDictionary::size() const {
  std::size_t n = file_words_;
  for (const auto& [word, variants] : added_) {
    const auto it = first_entry(word);
    n += it == entries_.end() || word_of(*it) != word;
  }
  return n;
}

}  // namespace talkhead
