// WAV encoding: a RIFF header and 16-bit PCM, written by hand (44 bytes of header are not
// worth FFmpeg's muxer), for speech made of other speech (tests, the long-speech inputs).
#include <algorithm>
#include <cstdint>

#include "media/media.hpp"

namespace talkhead {

std::string encode_wav(const Audio& audio) {
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [](std::uint16_t v) { return std::string(reinterpret_cast<const char*>(&v), 2); };
  const auto bytes = static_cast<std::uint32_t>(audio.samples.size() * 2);
  const auto rate = static_cast<std::uint32_t>(audio.sample_rate);
  std::string file = "RIFF" + u32(36 + bytes) + "WAVEfmt " + u32(16) + u16(1) + u16(1) + u32(rate) + u32(2 * rate) +
                     u16(2) + u16(16) + "data" + u32(bytes);
  file.reserve(file.size() + bytes);
  for (float s : audio.samples) {
    const auto v = static_cast<std::int16_t>(std::clamp(s * 32767.0f, -32768.0f, 32767.0f));
    file.append(reinterpret_cast<const char*>(&v), 2);
  }
  return file;
}

}  // namespace talkhead
