// Time-aligned labels: GRID .align, HTK .lab, Praat TextGrid, plain transcripts.
//
// Contract: every reader returns segments in seconds, sorted, non-overlapping, each with
// 0 <= start <= end, or throws InputError("FILE: problem") — unreadable, empty, a line that
// is not "START END LABEL", a non-numeric, negative, NaN/inf or out-of-order time.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace talkhead {

struct Segment {
  double start = 0.0;  // seconds
  double end = 0.0;    // seconds
  std::string label;
};
using Segments = std::vector<Segment>;

// The latest time a label may have: the longest input talkhead takes (4 hours; an hour of
// speech is animated today). Checked when labels are read, so a few bytes claiming days of
// labels cost nothing later (per-frame tokens are made for every 40 ms up to the last label).
constexpr double kMaxLabelSeconds = 4 * 3600.0;

struct TextGridTier {
  std::string name;
  Segments intervals;  // interval tiers only; point tiers are not read
};
struct TextGrid {
  double xmin = 0.0, xmax = 0.0;
  std::vector<TextGridTier> tiers;
  // The tier named `name` (case-insensitive), or nullptr.
  const TextGridTier* tier(const std::string& name) const;
};

// GRID word alignment: "START END WORD", times in 1/25000 s; "sil" marks silence.
Segments read_grid_align(const std::filesystem::path& path);
// HTK label file: "START END LABEL [SCORE...]", times in 100 ns units.
Segments read_htk_lab(const std::filesystem::path& path);
// Praat TextGrid, long or short text format (as written by Praat and the Montreal Forced Aligner).
TextGrid read_textgrid(const std::filesystem::path& path);
// Plain transcript: whitespace-separated words (lower-cased, punctuation other than ' removed).
std::vector<std::string> read_transcript(const std::filesystem::path& path);
std::vector<std::string> words_of(const std::string& text);

// Writes an HTK label file (100 ns units) atomically.
void write_htk_lab(const std::filesystem::path& path, const Segments& segments);

// One label per frame of `frame_count` frames at `fps`: frame k covers [k/fps, (k+1)/fps) and
// takes the label that overlaps it most (ties: the earlier segment). Frames no segment
// overlaps take `gap_label`.
std::vector<std::string> labels_per_frame(const Segments& segments, std::size_t frame_count, double fps,
                                          const std::string& gap_label);

// Checks ordering and ranges; throws InputError naming `origin` on the first violation.
void validate_segments(const Segments& segments, const std::string& origin);

}  // namespace talkhead
