#include "audio/voice_shift.hpp"

#include <rubberband/RubberBandStretcher.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace talkhead {
namespace {

double ratio(double semitones) { return std::pow(2.0, semitones / 12.0); }

}  // namespace

std::string VoiceShift::text() const {
  std::ostringstream s;
  s << pitch_semitones << ':' << formant_semitones;
  return s.str();
}

VoiceShift VoiceShift::parse(const std::string& text) {
  VoiceShift v;
  std::istringstream in(text);
  char colon = 0;
  if (!(in >> v.pitch_semitones >> colon >> v.formant_semitones) || colon != ':' || !(in >> std::ws).eof())
    throw InputError("options", "a voice shift is PITCH:FORMANTS in semitones (e.g. 7:3), not '" + text + "'");
  v.validate();
  return v;
}

void VoiceShift::validate() const {
  if (!(std::abs(pitch_semitones) <= 16) || !(std::abs(formant_semitones) <= 16))
    throw InputError("options", "a voice shift moves pitch and formants by at most 16 semitones");
}

std::string voice_shifter_version() { return std::string("rubberband-") + RUBBERBAND_VERSION; }

Audio shift_voice(const Audio& audio, const VoiceShift& shift) {
  shift.validate();
  if ((shift.pitch_semitones == 0 && shift.formant_semitones == 0) || audio.samples.empty()) return audio;
  using RB = RubberBand::RubberBandStretcher;
  // Offline: the whole take is studied first, and the output is aligned with the input (no
  // start delay to trim). One thread, so the samples do not depend on the machine.
  RB stretcher(static_cast<std::size_t>(audio.sample_rate), 1,
               RB::OptionProcessOffline | RB::OptionEngineFiner | RB::OptionThreadingNever | RB::OptionFormantPreserved,
               1.0, ratio(shift.pitch_semitones));
  // Rubber Band scales the formant envelope from the pitch-shifted one (its default, 1 / pitch,
  // keeps them), so the formants' own shift from the original is F - P of its scale.
  stretcher.setFormantScale(ratio(shift.formant_semitones - shift.pitch_semitones));
  const std::size_t n = audio.samples.size();
  stretcher.setExpectedInputDuration(n);
  constexpr std::size_t kBlock = 4096;
  for (std::size_t at = 0; at < n; at += kBlock) {
    const float* in = audio.samples.data() + at;
    stretcher.study(&in, std::min(kBlock, n - at), at + kBlock >= n);
  }
  Audio out;
  out.sample_rate = audio.sample_rate;
  out.samples.resize(n, 0.0f);
  std::size_t got = 0;
  auto drain = [&] {
    for (int ready; got < n && (ready = stretcher.available()) > 0;) {
      float* to = out.samples.data() + got;
      got += stretcher.retrieve(&to, std::min(n - got, static_cast<std::size_t>(ready)));
    }
  };
  for (std::size_t at = 0; at < n; at += kBlock) {
    const float* in = audio.samples.data() + at;
    stretcher.process(&in, std::min(kBlock, n - at), at + kBlock >= n);
    drain();
  }
  drain();  // what is left of a short tail stays silent
  for (float& s : out.samples) s = std::clamp(s, -1.0f, 1.0f);
  return out;
}

}  // namespace talkhead
