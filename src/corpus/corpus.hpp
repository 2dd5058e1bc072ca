// A corpus: a directory of media and labels matched by base name.
//
// Media are found in the directory itself or in video/, audio/, wav/; labels in align/
// (GRID), lab/ (HTK), textgrid/ or beside the media (*.TextGrid), txt/ (transcripts).
// Split files list one base name per line ('#' starts a comment).
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace talkhead {

struct SentenceFiles {
  std::string name;
  std::filesystem::path media;
  std::optional<std::filesystem::path> align, lab, textgrid, transcript;
};

struct Corpus {
  std::filesystem::path root;
  std::vector<SentenceFiles> sentences;  // sorted by name
  // Label files whose base name matches no media file.
  std::vector<std::filesystem::path> orphan_labels;
  const SentenceFiles* find(const std::string& name) const;
};

// Scans `dir`. Throws InputError if it is not a directory or holds no media at all.
Corpus scan_corpus(const std::filesystem::path& dir);

// Reads a split list and returns those sentences in the file's order. Throws InputError naming
// the split file for a name not in the corpus, a duplicate, or an empty list.
std::vector<SentenceFiles> read_split(const std::filesystem::path& split, const Corpus& corpus);

bool is_media_extension(const std::string& ext);

}  // namespace talkhead
