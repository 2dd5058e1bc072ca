#include "corpus/label_files.hpp"

#include <cctype>
#include <cmath>

#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {

std::string normalise_phone(const std::string& label) {
  std::string s;
  for (unsigned char c : label)
    if (!std::isdigit(c)) s += static_cast<char>(std::toupper(c));
  if (s.empty() || s == "SIL" || s == "SP" || s == "SPN" || s == "SL" || s == "PAU" || s == "<SIL>") return "SIL";
  return s;
}

LabelFileKind label_file_kind(const std::filesystem::path& path) {
  const std::string ext = to_lower(path.extension().string());
  if (ext == ".align") return LabelFileKind::align;
  if (ext == ".lab") return LabelFileKind::lab;
  if (ext == ".textgrid") return LabelFileKind::textgrid;
  throw InputError(path.string(), "unknown label format (expected .align, .lab or .TextGrid)");
}

Segments read_label_file(const std::filesystem::path& path) {
  switch (label_file_kind(path)) {
    case LabelFileKind::align:
      return read_grid_align(path);
    case LabelFileKind::lab:
      return read_htk_lab(path);
    case LabelFileKind::textgrid:
      break;
  }
  TextGrid g = read_textgrid(path);
  if (g.tiers.empty()) throw InputError(path.string(), "TextGrid has no interval tier");
  const TextGridTier* t = g.tier("phones");
  return t ? t->intervals : g.tiers.back().intervals;
}

std::vector<std::string> frame_tokens(const Segments& segments, double fps) {
  if (segments.empty()) return {};
  std::size_t frames = static_cast<std::size_t>(std::ceil(segments.back().end * fps - 1e-6));
  auto out = labels_per_frame(segments, frames, fps, "SIL");
  for (auto& t : out) t = normalise_phone(t);
  return out;
}

std::filesystem::path best_label_file(const SentenceFiles& s) {
  if (s.lab) return *s.lab;
  if (s.textgrid) return *s.textgrid;
  if (s.align) return *s.align;
  throw InputError(s.media.string(), "sentence has no label file (.lab, .TextGrid or .align)");
}

}  // namespace talkhead
