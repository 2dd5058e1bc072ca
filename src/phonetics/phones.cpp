#include "phonetics/phones.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include "core/text.hpp"

namespace talkhead {
namespace {

constexpr std::array<std::string_view, 40> kPhones = {
    "AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D",  "DH", "EH", "ER", "EY", "F",
    "G",  "HH", "IH", "IY", "JH", "K",  "L",  "M",  "N",  "NG", "OW", "OY", "P",  "R",
    "S",  "SH", "T",  "TH", "UH", "UW", "V",  "W",  "Y",  "Z",  "ZH", "SIL"};

// Neti et al. (2000): lip rounding decides the vowel groups; HH joins the open vowels and W
// the velars, as in their table.
constexpr std::array<Viseme, 13> kVisemes = {{
    {"open-vowel", "AO AH AA ER OY AW HH"},
    {"rounded-vowel", "UW UH OW"},
    {"mid-vowel", "AE EH EY AY"},
    {"spread-vowel", "IH IY"},
    {"alveolar-semivowel", "L R Y"},
    {"alveolar-fricative", "S Z"},
    {"alveolar", "T D N"},
    {"palato-alveolar", "SH ZH CH JH"},
    {"bilabial", "P B M"},
    {"dental", "TH DH"},
    {"labiodental", "F V"},
    {"velar", "NG K G W"},
    {"silence", "SIL"},
}};

}  // namespace

std::span<const std::string_view> phone_set() { return kPhones; }

bool is_phone(std::string_view label) { return std::find(kPhones.begin(), kPhones.end(), label) != kPhones.end(); }

std::span<const Viseme> viseme_classes() { return kVisemes; }

int viseme_of(std::string_view phone) {
  for (std::size_t v = 0; v < kVisemes.size(); ++v)
    for (const auto& p : split_ws(std::string(kVisemes[v].phones)))
      if (p == phone) return static_cast<int>(v);
  throw std::invalid_argument("not a phone: " + std::string(phone));
}

bool is_silence_word(std::string_view word) {
  const std::string w = to_lower(word);
  return w.empty() || w == "sil" || w == "sp" || w == "spn" || w == "<sil>";
}

}  // namespace talkhead
