// Label files (GRID .align, HTK .lab, Praat .TextGrid): their kind, their segments, the best one
// a sentence has, and their per-frame tokens for the VLMM and later stages.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "corpus/corpus.hpp"
#include "corpus/labels.hpp"
#include "core/frame_rate.hpp"

namespace talkhead {

// ARPAbet normalisation: upper case, stress digits removed (AY1 -> AY); silence and
// short-pause marks (sil, sp, spn, sl, pau, empty) become "SIL".
std::string normalise_phone(const std::string& label);

// The label file kinds, told by extension (case-insensitive): .align, .lab, .TextGrid.
enum class LabelFileKind { align, lab, textgrid };
// InputError naming the file for any other extension.
LabelFileKind label_file_kind(const std::filesystem::path& path);

// Segments of a label file chosen by its extension: .align (GRID words), .lab (HTK),
// .TextGrid (the tier named "phones", else the last interval tier).
Segments read_label_file(const std::filesystem::path& path);

// One token per 25 Hz frame (majority overlap; see labels_per_frame), frames up to the
// label file's end, phones normalised, gaps filled with SIL.
std::vector<std::string> frame_tokens(const Segments& segments, double fps = kFrameRate);

// The best label file a sentence has: lab, then TextGrid, then GRID align (words only).
std::filesystem::path best_label_file(const SentenceFiles& s);

}  // namespace talkhead
