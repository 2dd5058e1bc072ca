// Praat TextGrid reader. Both text formats carry the same values in the same order; the long
// one adds "name =" keys and "[n]" indices. So the file is reduced to its value tokens
// (numbers, quoted strings, <exists>) and read as the short format.
#include <cctype>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "corpus/labels.hpp"

namespace talkhead {
namespace {

struct Token {
  bool is_string;
  std::string text;
};

std::vector<Token> tokenize(const std::string& s, const std::string& file) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < s.size()) {
    char c = s[i];
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    if (c == '"') {  // Praat escapes a quote inside a string by doubling it
      std::string text;
      ++i;
      while (true) {
        if (i >= s.size()) throw InputError(file, "unterminated string (truncated file?)");
        if (s[i] == '"') {
          if (i + 1 < s.size() && s[i + 1] == '"') { text += '"'; i += 2; continue; }
          ++i;
          break;
        }
        text += s[i++];
      }
      out.push_back({true, text});
      continue;
    }
    if (c == '[') {  // "[3]" indices of the long format
      while (i < s.size() && s[i] != ']') ++i;
      ++i;
      continue;
    }
    if (c == '!') {  // comment to end of line
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j])) && s[j] != '"' && s[j] != '[') ++j;
    std::string word = s.substr(i, j - i);
    i = j;
    if (word == "<exists>" || parse_double(word)) out.push_back({false, word});
    // anything else is a key ("xmin", "=", "intervals:") of the long format
  }
  return out;
}

class Reader {
 public:
  Reader(std::vector<Token> t, std::string file) : t_(std::move(t)), file_(std::move(file)) {}
  std::string str() {
    need();
    if (!t_[i_].is_string) fail("expected a quoted string");
    return t_[i_++].text;
  }
  double num() {
    need();
    auto v = t_[i_].is_string ? std::nullopt : parse_double(t_[i_].text);
    if (!v) fail("expected a number");
    ++i_;
    return *v;
  }
  long long count(long long limit) {
    double v = num();
    if (v < 0 || v > limit || v != static_cast<long long>(v)) fail("implausible count");
    return static_cast<long long>(v);
  }
  bool at(const char* word) const { return i_ < t_.size() && !t_[i_].is_string && t_[i_].text == word; }
  void skip() { ++i_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, what + " at value " + std::to_string(i_ + 1) + " (not a TextGrid, or truncated)");
  }

 private:
  void need() const {
    if (i_ >= t_.size()) fail("unexpected end of file");
  }
  std::vector<Token> t_;
  std::string file_;
  std::size_t i_ = 0;
};

}  // namespace

const TextGridTier* TextGrid::tier(const std::string& name) const {
  for (const auto& t : tiers)
    if (to_lower(t.name) == to_lower(name)) return &t;
  return nullptr;
}

TextGrid read_textgrid(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::string text = read_file(path);
  if (trim(text).empty()) throw InputError(file, "empty file");
  if (text.size() >= 2 && static_cast<unsigned char>(text[0]) == 0xFE && static_cast<unsigned char>(text[1]) == 0xFF)
    throw InputError(file, "UTF-16 TextGrid is not supported; save it as UTF-8");
  if (!is_valid_utf8(text)) throw InputError(file, "not UTF-8 text");
  Reader r(tokenize(text, file), file);
  if (r.str() != "ooTextFile") r.fail("missing 'ooTextFile' header");
  if (r.str() != "TextGrid") r.fail("not a TextGrid object");
  TextGrid grid;
  grid.xmin = r.num();
  grid.xmax = r.num();
  if (!r.at("<exists>")) r.fail("expected <exists>");
  r.skip();
  long long ntiers = r.count(10000);
  for (long long k = 0; k < ntiers; ++k) {
    std::string cls = r.str();
    TextGridTier tier;
    tier.name = r.str();
    r.num();
    r.num();
    long long n = r.count(10'000'000);
    bool interval = cls == "IntervalTier";
    if (!interval && cls != "TextTier") r.fail("unknown tier class '" + cls + "'");
    for (long long i = 0; i < n; ++i) {
      if (interval) {
        double a = r.num(), b = r.num();
        tier.intervals.push_back({a, b, trim(r.str())});
      } else {
        r.num();
        r.str();
      }
    }
    if (interval) {
      validate_segments(tier.intervals, file + " tier '" + tier.name + "'");
      grid.tiers.push_back(std::move(tier));
    }
  }
  return grid;
}

}  // namespace talkhead
