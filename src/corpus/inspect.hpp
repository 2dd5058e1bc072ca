// Inspection of a corpus: decodes every sentence's streams (no pixels) and reads its labels,
// so that unusable items are found before any long computation starts.
#pragma once
#include <string>
#include <vector>

#include "corpus/corpus.hpp"

namespace talkhead {

struct SentenceReport {
  std::string name;
  std::size_t frames = 0;
  double duration = 0.0;  // seconds of video (or of audio, for audio-only media)
  double fps = 0.0;
  bool has_video = false, has_audio = false;
  std::vector<std::string> label_kinds;  // "align", "lab", "textgrid", "transcript"
  std::string problem;                   // empty if usable: "FILE: what is wrong"
};

// Labels may run past the media's end by at most this much (one 25 Hz frame): GRID's last
// silence is rounded to whole frames.
constexpr double kLabelOverrunTolerance = 0.04;

SentenceReport inspect_sentence(const SentenceFiles& s);
// Inspects all sentences in parallel; the result's order is the input's.
std::vector<SentenceReport> inspect_corpus(const std::vector<SentenceFiles>& sentences);

}  // namespace talkhead
