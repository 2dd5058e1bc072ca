// Pronouncing dictionary in CMUdict format ("word PH PH ...", variants as "word(2) ...").
//
// Contract: words are looked up lower-cased; pronunciations are normalised ARPAbet phones
// (see phones.hpp). Single letters also get their letter-name pronunciation ("f" -> EH F,
// "w" -> D AH B AH L Y UW) as the first variant, because in spelled material such as GRID's
// letter slot a letter is spoken by its name.
#pragma once
#include <filesystem>
#include <string>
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
  bool contains(const std::string& word) const { return !pronunciations(word).empty(); }
  std::size_t size() const { return entries_.size(); }

 private:
  std::unordered_map<std::string, std::vector<Pronunciation>> entries_;
};

}  // namespace talkhead
