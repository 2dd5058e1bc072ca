// Media files with chosen defects, made byte by byte for the tests of the media policy: an FLV
// whose video tags carry whatever timestamps a test names (intra-coded Sorenson H.263 frames
// from FFmpeg's encoder) beside PCM audio, and a WAV whose header claims any duration.
#pragma once
#include <string>
#include <utility>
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

// The defective files the CLI tests run every reader on, by file name: gap.flv (an hour-long
// jump after frame 40), back.flv (two frames stamped back in time), day.flv (audio alone whose
// header claims 24 hours), mute.flv (video without audio), short.flv (audio 0.8 s shorter than
// its 3 s of video).
std::vector<std::pair<std::string, std::string>> defective_media();

// A 16 kHz mono 16-bit WAV holding `seconds` of a tone whose header claims `claimed_seconds`.
std::string wav_claiming(double seconds, double claimed_seconds);

}  // namespace talkhead::test
