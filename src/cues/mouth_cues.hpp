// Mouth cues for animation tools (issue 16): the mouth shapes of Rhubarb Lip Sync over time,
// from phone segments.
//
// Shapes, as Rhubarb documents them: A closed (P B M); B slightly open, teeth together (most
// consonants, EE); C open (EH, AE); D wide open (AA); E slightly rounded (AO, ER); F puckered
// (UW, OW, W); and the extended G upper teeth on the lower lip (F, V), H tongue raised (long
// L), X idle (silence).
//
// Contract: cues_from_phones() returns cues that are contiguous, cover [0, duration] exactly,
// never repeat a shape in two neighbouring cues, and use only A-F and the allowed extended
// letters; InputError("cues", ...) for a bad extended-shape set or a non-positive duration.
#pragma once
#include <string>
#include <vector>

#include "phonetics/phone_alignment.hpp"

namespace talkhead {

struct MouthCue {
  double start = 0, end = 0;  // seconds
  char shape = 'X';
};

struct CueOptions {
  std::string extended_shapes = "GHX";  // which of G, H, X may be used (Rhubarb's default: all)
  double min_duration = 0.04;           // shorter cues join a neighbour (a closure A never does)
  void validate() const;
};

// The shape of a phone by the table alone (ARPAbet, "SIL" for silence), before the rules.
char phone_shape(const std::string& phone);

// The table, then the coarticulation rules: HH takes the next phone's shape; a consonant
// shown as B before a rounded vowel (E, F) takes its rounding; without G, H, X their phones
// show B, C, A; cues shorter than min_duration join the longer neighbour; silence after the
// last phone is idle.
std::vector<MouthCue> cues_from_phones(const PhoneAlignment& phones, double duration, const CueOptions& options = {});

}  // namespace talkhead
