#include "phonetics/phone_alignment.hpp"

#include <algorithm>
#include <cctype>

#include "core/error.hpp"
#include "core/text.hpp"
#include "corpus/label_files.hpp"
#include "phonetics/phones.hpp"

namespace talkhead {
std::vector<FrameLabel> frame_labels(const PhoneAlignment& alignment, std::size_t frame_count, double fps) {
  // The word first (majority overlap of its span), then the phone of that word that overlaps
  // the frame most, so a frame's phone always belongs to its word.
  Segments words;
  for (const auto& p : alignment) {
    if (!words.empty() && words.back().label == p.word && p.start <= words.back().end + 1e-9)
      words.back().end = p.end;
    else
      words.push_back({p.start, p.end, p.word});
  }
  auto frame_word = labels_per_frame(words, frame_count, fps, "sil");
  std::vector<FrameLabel> out(frame_count, {"SIL", "sil"});
  std::size_t first = 0;  // first phone that can still overlap frame k
  for (std::size_t k = 0; k < frame_count; ++k) {
    const double a = k / fps, b = (k + 1) / fps;
    while (first < alignment.size() && alignment[first].end <= a) ++first;
    double best = 0;
    for (std::size_t i = first; i < alignment.size() && alignment[i].start < b; ++i) {
      const auto& p = alignment[i];
      double overlap = std::min(b, p.end) - std::max(a, p.start);
      if (p.word == frame_word[k] && overlap > best) {
        best = overlap;
        out[k] = {p.phone, p.word};
      }
    }
  }
  return out;
}

Segments to_segments(const PhoneAlignment& alignment) {
  Segments out;
  for (const auto& p : alignment) out.push_back({p.start, p.end, p.phone});
  return out;
}

PhoneAlignment phones_from_label_file(const std::filesystem::path& path) {
  const std::string origin = path.string();
  const LabelFileKind kind = label_file_kind(path);
  if (kind == LabelFileKind::align)
    throw InputError(origin, "word timings only: phones need forced alignment (--align)");
  Segments phones = read_label_file(path);
  Segments words;
  if (kind == LabelFileKind::textgrid) {
    TextGrid tg = read_textgrid(path);
    if (const auto* t = tg.tier("words")) words = t->intervals;
  }
  PhoneAlignment out;
  for (const auto& s : phones) {
    PhoneSegment p{s.start, s.end, normalise_phone(s.label), "-"};
    if (!is_phone(p.phone)) throw InputError(origin, "'" + s.label + "' is not an ARPAbet phone or silence");
    const double mid = 0.5 * (s.start + s.end);
    for (const auto& w : words)
      if (w.start <= mid && mid < w.end) p.word = is_silence_word(to_lower(w.label)) ? "sil" : to_lower(w.label);
    if (p.phone == "SIL") p.word = "sil";
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace talkhead
