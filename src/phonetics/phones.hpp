// The phone set and the viseme map shared by every later stage.
//
// Phones are the 39 ARPAbet phones of CMUdict (stress removed) plus "SIL". Visemes group
// phones that look alike on the lips: the 13 classes of Neti et al. (2000), "Audio-visual
// speech recognition", final report of the JHU CLSP workshop, table 3 — four vowel groups,
// eight consonant groups by place of articulation, and silence.
#pragma once
#include <span>
#include <string>
#include <string_view>

namespace talkhead {

// The 40 phone labels, "SIL" last.
std::span<const std::string_view> phone_set();
bool is_phone(std::string_view label);
// Words that stand for silence in label files and decoder output: "", sil, sp, spn, <sil>
// (any case).
bool is_silence_word(std::string_view word);

struct Viseme {
  std::string_view name;         // e.g. "bilabial"
  std::string_view phones;       // space-separated members
};
// The 13 viseme classes the models take as input, in a fixed order (index = viseme id); the
// 15 visemes animation tools read (OVRLipSync's) are cues/ovr_visemes.hpp.
std::span<const Viseme> viseme_classes();
// Viseme id of a phone (normalised ARPAbet or SIL); throws std::invalid_argument otherwise.
int viseme_of(std::string_view phone);

}  // namespace talkhead
