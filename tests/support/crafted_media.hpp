// Media files with chosen defects, made byte by byte for the tests of the media policy: an FLV
// whose video tags carry whatever timestamps a test names (intra-coded Sorenson H.263 frames
// from FFmpeg's encoder) beside PCM audio, and a WAV whose header claims any duration.
#pragma once
#include <string>
#include <vector>

namespace talkhead::test {

struct CraftedFlv {
  std::vector<int> video_ms;  // the timestamp of each video frame, in milliseconds
  double audio_seconds = 0;   // of a 11025 Hz tone; 0: no audio stream
  int width = 64, height = 48;
  double claimed_seconds = 0;  // the duration its onMetaData states; 0: no metadata
};

// The bytes of the FLV file.
std::string crafted_flv(const CraftedFlv& spec);
// Frame times of a regular video: `frames` frames at `fps` from `start_ms`.
std::vector<int> regular_ms(int frames, double fps = 25, int start_ms = 0);

// A 16 kHz mono 16-bit WAV holding `seconds` of a tone whose header claims `claimed_seconds`.
std::string wav_claiming(double seconds, double claimed_seconds);

}  // namespace talkhead::test
