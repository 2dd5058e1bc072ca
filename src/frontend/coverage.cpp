#include "frontend/coverage.hpp"

#include <fmt/format.h>

#include <algorithm>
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
    const auto unmatched = std::count_if(f.labels.begin(), f.labels.end(),
                                         [](const FrameLabel& l) { return l.word == kUnmatchedWord; });
    out.push_back({f.name, c.seconds, c.speech_seconds, static_cast<double>(unmatched) / kFrameRate});
  }
  return out;
}

std::string file_speech_warning(const FileSpeech& f) {
  std::string out;
  if (f.seconds > 0 && f.speech_seconds < kMinSpeechShare * f.seconds)
    out = fmt::format("{}: {:.1f} s of speech found in its {:.1f} s (a take without speech, or a transcript that "
                      "does not fit it); trained on as silence",
                      f.name, f.speech_seconds, f.seconds);
  if (f.unmatched_seconds > 0)
    out += fmt::format("{}{}: {:.1f} s of its {:.1f} s do not fit its transcript (the words there were not found in "
                       "the audio: a transcript that differs from what was said); its utterances there are left out",
                       out.empty() ? "" : "; ", f.name, f.unmatched_seconds, f.seconds);
  return out;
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
