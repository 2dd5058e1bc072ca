// Mouth cues for animation tools: the mouth shapes of Rhubarb Lip Sync over time,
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

#include <Eigen/Core>

#include "phonetics/phone_alignment.hpp"

namespace talkhead {

struct MouthCue {
  double start = 0, end = 0;  // seconds
  char shape = 'X';
};

struct CueOptions {
  std::string extended_shapes = "GHX";  // which of G, H, X may be used (Rhubarb's default: all)
  double min_duration = 0.04;           // shorter cues join a neighbour (a closure A never does)
  // Shapes from a synthesised mouth (cues_from_mouth), on its controls in [0, 1]: lip opening
  // from open_c up is C, from open_d up D; rounding from round_e up is E, from round_f up (with
  // the lips less open than open_c) F. Chosen on the validation split (docs/animation-tools.md).
  double open_c = 0.35, open_d = 0.65, round_e = 0.75, round_f = 0.9;
  void validate() const;
  // The idle (silent) mouth: X, or A when the cues may not use X (as Rhubarb maps it).
  char idle_shape() const { return extended_shapes.find('X') != std::string::npos ? 'X' : 'A'; }
};

// The shape of a phone by the table alone (ARPAbet, "SIL" for silence), before the rules.
char phone_shape(const std::string& phone);

// The table, then the coarticulation rules: HH takes the next phone's shape; a consonant
// shown as B before a rounded vowel (E, F) takes its rounding; without G, H, X their phones
// show B, C, A; cues shorter than min_duration join the longer neighbour; silence after the
// last phone is idle.
std::vector<MouthCue> cues_from_phones(const PhoneAlignment& phones, double duration, const CueOptions& options = {});

// Cues from a synthesised mouth and its phones (`--model`): per video frame, silence is X, a
// bilabial A, F and V G, and every other phone shows what the mouth does: B, C, D by the lip
// opening, E, F by the rounding (controls: frames x the six mouth controls of
// mouth_controls.hpp, normalised), an L H when the lips are half open; then the same gap,
// join and minimum-duration rules. `frames` and `controls` have one row per frame at `fps`.
std::vector<MouthCue> cues_from_mouth(const std::vector<FrameLabel>& frames, const Eigen::MatrixXd& controls,
                                      double fps, double duration, const CueOptions& options = {});

// The shape a mouth shows by its opening and rounding alone (controls in [0, 1]): F, E, D, C
// or B, as cues_from_mouth() decides for a phone the table leaves to the mouth.
char shape_of_mouth(double opening, double rounding, const CueOptions& options = {});

// The shapes' openness (X, A = 0 < B = 1 < E, F, G, H = 2 < C = 3 < D = 4): what the lips'
// opening is compared with.
int shape_openness(char shape);

}  // namespace talkhead
