#include "corpus/frame_labels.hpp"

#include <cctype>
#include <cmath>

#include "core/error.hpp"

namespace talkhead {

std::string normalise_phone(const std::string& label) {
  std::string s;
  for (unsigned char c : label)
    if (!std::isdigit(c)) s += static_cast<char>(std::toupper(c));
  if (s.empty() || s == "SIL" || s == "SP" || s == "SPN" || s == "SL" || s == "PAU" || s == "<SIL>") return "SIL";
  return s;
}

Segments read_label_file(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".align") return read_grid_align(path);
  if (ext == ".lab") return read_htk_lab(path);
  if (ext == ".textgrid") {
    TextGrid g = read_textgrid(path);
    if (g.tiers.empty()) throw InputError(path.string(), "TextGrid has no interval tier");
    const TextGridTier* t = g.tier("phones");
    return t ? t->intervals : g.tiers.back().intervals;
  }
  throw InputError(path.string(), "unknown label format (expected .align, .lab or .TextGrid)");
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
