// Pronouncing dictionary in CMUdict format ("word PH PH ...", variants as "word(2) ...").
//
// Contract: words are looked up lower-cased; pronunciations are normalised ARPAbet phones
// (see phones.hpp). Single letters also get their letter-name pronunciation ("f" -> EH F,
// "w" -> D AH B AH L Y UW) as the first variant, because in spelled material such as GRID's
// letter slot a letter is spoken by its name.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace talkhead {

using Pronunciation = std::vector<std::string>;

class PronouncingDictionary {
 public:
  // Reads a CMUdict-format file; throws InputError on an unreadable file, a line without
  // phones, or a phone outside the ARPAbet set.
  static PronouncingDictionary load(const std::filesystem::path& path);
  // The CMUdict of the installed pocketsphinx-en-us package, or $TALKHEAD_DICT.
  static std::filesystem::path default_path();

  void add(const std::string& word, Pronunciation pronunciation);
  // All variants in file order (letter name first for single letters); empty if unknown.
  std::vector<Pronunciation> pronunciations(const std::string& word) const;
  std::size_t size() const;  // distinct words

 private:
  // CMUdict has 134k entries: kept as strings in maps they took 45 MB and 0.25 s to load (a
  // fifth of a one-line synth), so the file's words live in one arena, their phones as
  // phone_set() indices in one array, the entries sorted by word.
  struct Entry {
    std::uint32_t word = 0, word_size = 0;  // into words_
    std::uint32_t phones = 0, phone_count = 0;  // into phones_
  };
  std::vector<Entry>::const_iterator first_entry(std::string_view word) const;
  std::string_view word_of(const Entry& e) const { return std::string_view(words_).substr(e.word, e.word_size); }
  std::string words_;
  std::vector<std::uint8_t> phones_;
  std::vector<Entry> entries_;  // by word, each word's variants in file order
  std::size_t file_words_ = 0;
  std::unordered_map<std::string, std::vector<Pronunciation>> added_;  // by add()
};

}  // namespace talkhead
