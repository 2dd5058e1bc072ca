// The media readers on the fuzzer's bytes through the byte source (an upload's path): audio
// whole and a piece at a time, video counted and with pixels, and the policy's frame count.
// Debian's FFmpeg is not instrumented: this guards talkhead's code around it (bounds,
// allocations, hangs); a finding inside FFmpeg itself is reported, not patched.
#include "core/log.hpp"
#include "fuzz_common.hpp"
#include "media/media.hpp"
#include "media/media_policy.hpp"

using namespace talkhead;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  init_logging(spdlog::level::err);  // the policy's warnings would bury libFuzzer's output
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  MediaSource source = MediaSource::from_bytes(std::string(reinterpret_cast<const char*>(data), size), "fuzz-input");
  // Bounds a fuzzer's run can afford (the defaults allow 4 h and 4 GiB of frames).
  source.with_max_seconds(600);
  VideoDecodeOptions counting{kFrameRate, false};
  counting.max_frame_pixels = 1920LL * 1080;
  VideoDecodeOptions pictures = counting;
  pictures.pixels = true;
  pictures.max_decoded_bytes = 256.0 * 1024 * 1024;
  double audio_seconds = -1;
  fuzz::expect_clean([&] { audio_seconds = decode_audio(source).duration(); });
  fuzz::expect_clean([&] {
    AudioReader reader(source, 8000);
    float piece[777];
    while (reader.read(piece, 777) > 0) {
    }
  });
  fuzz::expect_clean([&] {
    const Video v = decode_video(source, counting);
    if (audio_seconds >= 0) reconcile_frames(source, v.frames.size(), audio_seconds, kFrameRate);
  });
  fuzz::expect_clean([&] { decode_video(source, pictures); });
  return 0;
}
