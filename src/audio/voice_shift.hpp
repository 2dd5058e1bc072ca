// Another voice saying the same words: the speech's pitch and its formants (the vocal
// tract's resonances) scaled apart, its timing kept, by the Rubber Band Library (R3 engine,
// offline, one thread). Training learns the networks' audio inputs from such voices of its
// speaker too (FrontEndOptions::voice_shifts), so that speech of a higher or deeper voice
// moves the lips as the speaker's own does.
//
// Contract: shift_voice() returns audio of the same rate and sample count, a function of the
// input and the shift alone (the same samples on every run and thread count). A shift of 0
// semitones in both is the input itself. Requires |pitch|, |formants| <= 16 semitones
// (InputError("options", ...) otherwise). Both shifts are from the original voice: 7:0 raises
// the pitch and keeps the formants where they were, 0:3 moves the formants alone.
#pragma once
#include <string>

#include "media/media.hpp"

namespace talkhead {

struct VoiceShift {
  double pitch_semitones = 0;
  double formant_semitones = 0;
  // "PITCH:FORMANTS" in semitones, e.g. "7:3"; parse() throws InputError("options", ...).
  std::string text() const;
  static VoiceShift parse(const std::string& text);
  void validate() const;
};

Audio shift_voice(const Audio& audio, const VoiceShift& shift);

// The shifter's name and version (for cache keys: another version may give other samples).
std::string voice_shifter_version();

}  // namespace talkhead
