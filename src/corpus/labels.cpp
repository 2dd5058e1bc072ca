#include "corpus/labels.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {
namespace {

std::string read_text_file(const std::filesystem::path& path) {
  std::string text = read_file(path);
  if (trim(text).empty()) throw InputError(path.string(), "empty file");
  if (!is_valid_utf8(text)) throw InputError(path.string(), "not UTF-8 text");
  if (text.find('\0') != std::string::npos) throw InputError(path.string(), "binary data, expected text");
  return text;
}

// Reads "START END LABEL ..." lines with times in `units_per_second`.
Segments read_timed_lines(const std::filesystem::path& path, double units_per_second, const char* format) {
  const std::string file = path.string();
  Segments segs;
  auto lines = lines_of(read_text_file(path));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    auto f = split_ws(lines[i]);
    if (f.empty()) continue;
    const std::string where = "line " + std::to_string(i + 1) + ": ";
    if (f.size() < 3) throw InputError(file, where + "expected START END LABEL (" + format + ")");
    auto a = parse_double(f[0]), b = parse_double(f[1]);
    if (!a || !b) throw InputError(file, where + "time is not a finite number");
    segs.push_back({*a / units_per_second, *b / units_per_second, f[2]});
  }
  if (segs.empty()) throw InputError(file, "no labels");
  validate_segments(segs, file);
  return segs;
}

}  // namespace

void validate_segments(const Segments& segs, const std::string& origin) {
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const auto& s = segs[i];
    const std::string where = "label " + std::to_string(i + 1) + " (" + s.label + "): ";
    if (s.start < 0) throw InputError(origin, where + "negative time");
    if (s.end < s.start) throw InputError(origin, where + "ends before it starts");
    if (s.end > kMaxLabelSeconds)
      throw InputError(origin, where + "ends after 4 hours, the longest input talkhead takes");
    if (i > 0 && s.start < segs[i - 1].end - 1e-9)
      throw InputError(origin, where + "overlaps or precedes the label before it");
  }
}

Segments read_grid_align(const std::filesystem::path& path) { return read_timed_lines(path, 25000.0, "GRID .align"); }

Segments read_htk_lab(const std::filesystem::path& path) { return read_timed_lines(path, 1e7, "HTK .lab"); }

std::vector<std::string> words_of(const std::string& text) {
  std::vector<std::string> words;
  for (auto& w : split_ws(text)) {
    std::string clean;
    for (unsigned char c : w)
      if (std::isalnum(c) || c == '\'' || c >= 0x80) clean += static_cast<char>(std::tolower(c));
    if (!clean.empty()) words.push_back(clean);
  }
  return words;
}

std::vector<std::string> read_transcript(const std::filesystem::path& path) {
  auto words = words_of(read_text_file(path));
  if (words.empty()) throw InputError(path.string(), "transcript has no words");
  return words;
}

void write_htk_lab(const std::filesystem::path& path, const Segments& segments) {
  std::ostringstream out;
  for (const auto& s : segments)
    out << static_cast<long long>(s.start * 1e7 + 0.5) << ' ' << static_cast<long long>(s.end * 1e7 + 0.5) << ' '
        << s.label << '\n';
  write_file_atomic(path, out.str());
}

std::vector<std::string> labels_per_frame(const Segments& segments, std::size_t frame_count, double fps,
                                          const std::string& gap_label) {
  std::vector<std::string> out(frame_count, gap_label);
  std::size_t j = 0;  // first segment that may still overlap frame k
  for (std::size_t k = 0; k < frame_count; ++k) {
    double a = k / fps, b = (k + 1) / fps;
    while (j < segments.size() && segments[j].end <= a) ++j;
    double best = 0.0;
    for (std::size_t i = j; i < segments.size() && segments[i].start < b; ++i) {
      double overlap = std::min(b, segments[i].end) - std::max(a, segments[i].start);
      if (overlap > best + 1e-12) {
        best = overlap;
        out[k] = segments[i].label;
      }
    }
  }
  return out;
}

}  // namespace talkhead
