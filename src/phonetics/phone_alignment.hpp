// Phone labels as data: timed phone segments (what alignment and recognition produce and label
// files hold), their per-frame view at the video rate, and their conversion to and from label
// files. No decoder here: aligner.hpp makes these, everything downstream reads them.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "corpus/labels.hpp"
#include "core/frame_rate.hpp"

namespace talkhead {

struct PhoneSegment {
  double start = 0.0;  // seconds
  double end = 0.0;    // seconds, exclusive
  std::string phone;   // ARPAbet or SIL
  std::string word;    // the word the phone belongs to; "sil" for silence; "-" if unknown;
                       // kUnmatchedWord for speech its transcript does not describe
};

// The word of phones a transcript was aligned to but does not describe (aligner.hpp): the
// phones are the transcript's forced onto speech they do not fit (SIL where a stand-in took a
// word), so they are not what was said.
inline constexpr const char* kUnmatchedWord = "<unmatched>";
using PhoneAlignment = std::vector<PhoneSegment>;

// One (phone, word) per frame at `fps` for `frame_count` frames, by majority overlap
// (labels_per_frame); frames no phone covers are SIL/sil.
struct FrameLabel {
  std::string phone;
  std::string word;
};
std::vector<FrameLabel> frame_labels(const PhoneAlignment& alignment, std::size_t frame_count, double fps = kFrameRate);

// Phone segments of an already phone-level label file (HTK .lab or TextGrid with a phone tier),
// words from a TextGrid "words" tier when present, "-" otherwise.
PhoneAlignment phones_from_label_file(const std::filesystem::path& path);

// Phone segments as plain Segments (for HTK .lab output).
Segments to_segments(const PhoneAlignment& alignment);

}  // namespace talkhead
