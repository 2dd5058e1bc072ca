#include "frontend/coverage.hpp"

#include <fmt/format.h>

#include <set>

#include "core/frame_rate.hpp"
#include "phonetics/phones.hpp"

namespace talkhead {

DataCoverage data_coverage(const std::vector<SentenceData>& sentences) {
  DataCoverage c;
  std::set<std::string> seen;
  std::size_t frames = 0, speech = 0;
  for (const auto& s : sentences) {
    frames += s.frames;
    for (const auto& label : s.labels) {
      if (label.phone == "SIL" || !is_phone(label.phone)) continue;
      ++speech;
      seen.insert(label.phone);
    }
  }
  c.seconds = static_cast<double>(frames) / kFrameRate;
  c.speech_seconds = static_cast<double>(speech) / kFrameRate;
  std::set<int> visemes;
  for (const auto phone : phone_set()) {
    if (phone == "SIL") continue;
    if (seen.count(std::string(phone))) {
      ++c.phones;
      visemes.insert(viseme_of(phone));
    } else {
      c.phones_missing.emplace_back(phone);
    }
  }
  c.visemes = visemes.size();
  return c;
}

std::vector<FileSpeech> file_speech(const std::vector<SentenceData>& files) {
  std::vector<FileSpeech> out;
  for (const auto& f : files) {
    const DataCoverage c = data_coverage({f});
    out.push_back({f.name, c.seconds, c.speech_seconds});
  }
  return out;
}

std::string file_speech_warning(const FileSpeech& f) {
  if (f.seconds <= 0 || f.speech_seconds >= kMinSpeechShare * f.seconds) return "";
  return fmt::format("{}: {:.1f} s of speech found in its {:.1f} s (a take without speech, or a transcript that "
                     "does not fit it); trained on as silence",
                     f.name, f.speech_seconds, f.seconds);
}

std::string coverage_warning(const DataCoverage& c) {
  const std::size_t all_visemes = viseme_classes().size() - 1;  // silence is not spoken
  std::string out;
  if (c.speech_seconds < kMinSpeechMinutes * 60)
    out = fmt::format("{} of speech, less than the {:g} minutes below which the mouth follows the words "
                      "markedly worse",
                      c.speech_seconds < 60 ? fmt::format("{:.1f} s", c.speech_seconds)
                                            : fmt::format("{:.1f} minutes", c.speech_seconds / 60),
                      kMinSpeechMinutes);
  if (c.visemes < all_visemes)
    out += fmt::format("{}{} of the {} visemes are never spoken", out.empty() ? "" : "; ", all_visemes - c.visemes,
                       all_visemes);
  return out;
}

}  // namespace talkhead
