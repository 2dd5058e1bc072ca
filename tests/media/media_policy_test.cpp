// The media policy (media/media_policy.hpp) on media crafted with each defect, read from bytes
// (the byte-source reader) and from files, and the byte source against the file reader on
// the corpus.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "core/error.hpp"
#include "media/media.hpp"
#include "media/media_policy.hpp"
#include "support/crafted_media.hpp"
#include "test_paths.hpp"

using namespace talkhead;
using namespace talkhead::test;

namespace {

MediaSource flv(const CraftedFlv& spec, const std::string& name = "crafted.flv") {
  return MediaSource::from_bytes(crafted_flv(spec), name);
}

// The message of the InputError `f` throws ("" when it throws none).
template <typename F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST(MediaSource, BytesDecodeAsTheFileDoes) {
  const auto path = mini_video("bbaf3s");
  const MediaSource bytes = MediaSource::from_bytes(file_bytes(path), "upload.mpg");
  EXPECT_EQ(bytes.stem(), "upload");
  const Audio a = decode_audio(path), b = decode_audio(bytes);
  EXPECT_EQ(a.samples, b.samples);
  const Video v = decode_video(path), w = decode_video(bytes);
  ASSERT_EQ(v.frames.size(), w.frames.size());
  for (std::size_t k = 0; k < v.frames.size(); k += 20) EXPECT_EQ(v.frames[k].image.data, w.frames[k].image.data);
  EXPECT_EQ(media_frame_count(bytes, b.duration()), 75u);
}

TEST(MediaSource, BadBytesNameTheSource) {
  EXPECT_EQ(input_error([] { decode_audio(MediaSource::from_bytes("", "empty.wav")); }), "empty.wav: empty file");
  const std::string garbage = input_error([] { decode_audio(MediaSource::from_bytes(std::string(4096, 'x'), "junk.mp4")); });
  EXPECT_EQ(garbage.rfind("junk.mp4: ", 0), 0u) << garbage;
  // Every prefix of a real file: an error naming it or fewer samples, never a crash.
  const std::string real = file_bytes(mini_video("bbaf3s"));
  for (std::size_t cut : {std::size_t{10}, std::size_t{2000}, real.size() / 3, real.size() - 7}) {
    try {
      const Audio a = decode_audio(MediaSource::from_bytes(real.substr(0, cut), "cut.mpg"));
      EXPECT_LE(a.duration(), 3.05);
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut.mpg: ", 0), 0u) << e.what();
    }
  }
}

TEST(MediaPolicy, CraftedRegularFileDecodesExactly) {
  const MediaSource s = flv({regular_ms(75), 3.0});
  const Video v = decode_video(s);
  ASSERT_EQ(v.frames.size(), 75u);
  EXPECT_EQ(v.width, 64);
  EXPECT_NEAR(v.frames[10].time, 0.4, 1e-6);
  const Audio a = decode_audio(s);
  EXPECT_NEAR(a.duration(), 3.0, 0.01);
  EXPECT_EQ(media_frame_count(s, a.duration()), 75u);
  EXPECT_TRUE(s.warnings().empty());
}

TEST(MediaPolicy, AnHourLongTimestampGapIsAnErrorNamingTheFile) {
  auto ms = regular_ms(40);
  for (int t : regular_ms(35, 25, 3'600'000)) ms.push_back(t);
  const std::string e = input_error([&] { decode_video(flv({ms, 3.0}, "gap.flv")); });
  EXPECT_EQ(e.rfind("gap.flv: video timestamps jump by 3598.44 s after frame 40", 0), 0u) << e;
}

TEST(MediaPolicy, GapsWithinTheBoundAreFilledByNearestFrames) {
  auto ms = regular_ms(25);                                         // 0 .. 0.96 s
  for (int t : regular_ms(50, 25, 2000)) ms.push_back(t);            // 2.00 .. 3.96 s
  const Video v = decode_video(flv({ms, 0}), {25.0, false});
  EXPECT_EQ(v.frames.size(), 100u);  // 4 s at 25 fps: the 1.04 s gap filled
  EXPECT_NEAR(v.frames[30].time, 0.96, 1e-6);  // 1.2 s: nearest is the last frame before the gap
  EXPECT_NEAR(v.frames[60].time, 2.4, 1e-6);
}

TEST(MediaPolicy, TimestampsGoingBackwardsAreDroppedWithAWarning) {
  auto ms = regular_ms(75);
  ms[30] = 400;  // goes back to 0.4 s, then on
  ms[31] = 440;
  const MediaSource s = flv({ms, 3.0}, "back.flv");
  const Video v = decode_video(s, {25.0, false});
  EXPECT_EQ(v.frames.size(), 75u);  // 73 frames, resampled over 3 s: the two missing ones repeated
  for (std::size_t k = 1; k < v.frames.size(); ++k) EXPECT_GE(v.frames[k].time, v.frames[k - 1].time);
  ASSERT_EQ(s.warnings().size(), 1u);
  EXPECT_EQ(s.warnings()[0], "back.flv: 2 video frames with out-of-order timestamps were dropped");
}

TEST(MediaPolicy, AudioSlightlyShorterIsTrimmedToTheOverlapWithAWarning) {
  const MediaSource s = flv({regular_ms(75), 2.2}, "short.flv");  // 0.8 s less audio than video
  const Audio a = decode_audio(s);
  EXPECT_EQ(media_frame_count(s, a.duration()), 55u);
  ASSERT_EQ(s.warnings().size(), 1u);
  EXPECT_EQ(s.warnings()[0],
            "short.flv: audio (2.20 s) and video (3.00 s) differ by 0.80 s: both trimmed to their overlap of 55 frames");
  // Two frames apart is agreement: no trim, no warning.
  const MediaSource close = flv({regular_ms(75), 2.93});
  EXPECT_EQ(media_frame_count(close, decode_audio(close).duration()), 75u);
  EXPECT_TRUE(close.warnings().empty());
}

TEST(MediaPolicy, StreamsFurtherApartThanTheToleranceAreAnError) {
  const MediaSource s = flv({regular_ms(100), 1.5}, "apart.flv");
  const std::string e = input_error([&] { media_frame_count(s, decode_audio(s).duration()); });
  EXPECT_EQ(e, "apart.flv: audio (1.50 s) and video (4.00 s) differ by 2.50 s, more than the 2.00 s allowed "
               "(max(2 s, 2 %) of the longer)");
  EXPECT_DOUBLE_EQ(length_tolerance_seconds(50), 2.0);
  EXPECT_DOUBLE_EQ(length_tolerance_seconds(3600), 72.0);
}

TEST(MediaPolicy, VideoWithoutAudioIsAnAudioError) {
  const std::string e = input_error([] { decode_audio(flv({regular_ms(50), 0}, "mute.flv")); });
  EXPECT_EQ(e, "mute.flv: has no decodable audio stream");
}

TEST(MediaPolicy, AHeaderClaimingADayIsATruncatedFile) {
  CraftedFlv day{regular_ms(75), 0};
  day.claimed_seconds = 24 * 3600.0;
  EXPECT_EQ(input_error([&] { decode_video(flv(day, "day.flv"), {25.0, false}); }),
            "day.flv: the video ends at 3.00 s although its header states 86400.00 s: a truncated file");
  CraftedFlv audio_day{{}, 3.0};
  audio_day.claimed_seconds = 24 * 3600.0;
  EXPECT_EQ(input_error([&] { decode_audio(flv(audio_day, "day.flv")); }),
            "day.flv: the audio ends at 3.00 s although its header states 86400.00 s: a truncated file");
  // A second short of its header: read to where it ends, with a warning.
  CraftedFlv near{regular_ms(75), 0};
  near.claimed_seconds = 4.0;
  const MediaSource s = flv(near, "near.flv");
  EXPECT_EQ(decode_video(s, {25.0, false}).frames.size(), 75u);
  ASSERT_EQ(s.warnings().size(), 1u);
  EXPECT_EQ(s.warnings()[0], "near.flv: the video ends at 3.00 s although its header states 4.00 s: read to where it ends");
}

TEST(MediaPolicy, AWavHeaderClaimingADayReservesWhatTheFileCanHold) {
  const std::string bytes = wav_claiming(3.0, 24 * 3600.0);
  const Audio a = decode_audio(MediaSource::from_bytes(bytes, "day.wav"));  // FFmpeg reads to the end
  EXPECT_NEAR(a.duration(), 3.0, 1e-3);
  EXPECT_LE(a.samples.capacity(), 8 * bytes.size());  // not the 1.4 billion samples claimed
}

TEST(MediaPolicy, TheAudioReservationIsCappedByTheMaximumAndTheFileSize) {
  // An honest hour-long WAV (115.2 MB): the claim and 1 % over.
  EXPECT_EQ(audio_reservation(3600, 14400, 115'200'044, 16000), 58'180'096u);
  // A 100 KB file claiming 4 hours: what 100 KB can hold, not 230 million samples.
  EXPECT_EQ(audio_reservation(14400, 14400, 100'000, 16000), 800'000u);
  // A claim beyond the maximum is held to the maximum; no claim or no size reserves nothing.
  EXPECT_EQ(audio_reservation(86400, 10, 1'000'000'000, 16000), 165'696u);
  EXPECT_EQ(audio_reservation(0, 14400, 100'000, 16000), 0u);
  EXPECT_EQ(audio_reservation(10, 14400, 0, 16000), 0u);
}

TEST(MediaPolicy, MediaLongerThanTheMaximumIsAnError) {
  MediaSource wav = MediaSource::from_bytes(wav_claiming(3.0, 3.0), "long.wav");
  wav.with_max_seconds(2.0);
  EXPECT_EQ(input_error([&] { decode_audio(wav); }),
            "long.wav: is longer than the 2.00 s a medium may last (--max-media-seconds)");
  MediaSource video = flv({regular_ms(75), 0}, "long.flv");
  video.with_max_seconds(2.0);
  EXPECT_EQ(input_error([&] { decode_video(video, {25.0, false}); }),
            "long.flv: is longer than the 2.00 s a medium may last (--max-media-seconds)");
  EXPECT_EQ(default_max_media_seconds(), kDefaultMaxMediaSeconds);
}

TEST(MediaPolicy, OversizedFramesAreRefusedBeforeDecoding) {
  const std::string e = input_error([] { decode_video(flv({regular_ms(2), 0, 4200, 4100}, "huge.flv")); });
  EXPECT_EQ(e, "huge.flv: video frames of 4200x4100 pixels (at most 16777216 pixels a frame)");
}

// fuzz_media's first finding: an MPEG whose audio stream has a custom channel layout was
// copied into an uninitialised AVChannelLayout, which av_channel_layout_copy frees first
// (a SEGV under ASan). Read now as any other damaged file: decoded, or one clean error.
TEST(MediaPolicy, AFuzzedChannelLayoutIsReadCleanly) {
  const auto path = std::filesystem::path(TALKHEAD_SOURCE_DIR) / "tests/media/data/fuzz-channel-layout.mpg";
  ASSERT_TRUE(std::filesystem::exists(path));
  const std::string e = input_error([&] { decode_audio(path); });
  EXPECT_TRUE(e.empty() || e.rfind(path.string() + ": ", 0) == 0) << e;
}

// Another of fuzz_media's findings (a SEGV inside libswresample under ASan): decoded frames of
// another format than the stream's header gave were handed to the resampler set up for the
// header's, which read planes the frames did not have.
TEST(MediaPolicy, AFuzzedFormatChangeIsReadCleanly) {
  const auto path = std::filesystem::path(TALKHEAD_SOURCE_DIR) / "tests/media/data/fuzz-format-change.bin";
  ASSERT_TRUE(std::filesystem::exists(path));
  const std::string e = input_error([&] { decode_audio(path); });
  EXPECT_TRUE(e.empty() || e.rfind(path.string() + ": ", 0) == 0) << e;
}

// An MP2 stream of 1 s of a mono tone, then 1 s of the same tone in stereo (two streams
// concatenated, as an edit might leave them): the resampler follows the change, all 2 s read.
TEST(MediaPolicy, AudioWhoseChannelsChangeMidStreamIsReadWhole) {
  const auto path = std::filesystem::path(TALKHEAD_SOURCE_DIR) / "tests/media/data/mono-then-stereo.mp2";
  ASSERT_TRUE(std::filesystem::exists(path));
  const Audio a = decode_audio(path, 16000);
  EXPECT_NEAR(a.duration(), 2.0, 0.1);
  double first = 0, second = 0;  // the tone's energy in each half: both sound
  for (std::size_t k = 0; k < a.samples.size(); ++k) (k < a.samples.size() / 2 ? first : second) += a.samples[k] * a.samples[k];
  EXPECT_GT(first, 0.1 * second);
  EXPECT_GT(second, 0.1 * first);
}

TEST(MediaPolicy, AudioAtAFewHertzIsRefusedBeforeItIsResampled) {
  std::string wav = wav_claiming(0.5, 0.5);
  const std::uint32_t rate = 1, byte_rate = 2;
  std::memcpy(&wav[24], &rate, 4);  // a 1 Hz header: each packet would resample to millions
  std::memcpy(&wav[28], &byte_rate, 4);
  EXPECT_EQ(input_error([&] { decode_audio(MediaSource::from_bytes(wav, "slow.wav")); }),
            "slow.wav: audio at 1 Hz (talkhead reads 1000 to 768000 Hz)");
}

TEST(MediaPolicy, BytesThatNameOtherFilesDoNotOpenThem) {
  // A concat list or a playlist naming a readable file: from bytes (an upload) FFmpeg must not
  // read the machine's files.
  const std::string file = mini_video("bbaf3s").string();
  for (const auto& list :
       {std::pair<std::string, std::string>{"list.ffconcat", "ffconcat version 1.0\nfile " + file + "\n"},
        {"list.m3u8", "#EXTM3U\n#EXT-X-TARGETDURATION:3\n#EXTINF:3.0,\n" + file + "\n#EXT-X-ENDLIST\n"}}) {
    const std::string& name = list.first;
    const std::string e = input_error([&] { decode_audio(MediaSource::from_bytes(list.second, name)); });
    EXPECT_EQ(e.rfind(name + ": not a readable media file", 0), 0u) << (e.empty() ? "the named file was read" : e);
  }
}

namespace {

// Every frame for_each_video_frame hands on, with its pixels.
std::vector<VideoFrame> frame_by_frame(const MediaSource& s, std::size_t stop_after = 0) {
  std::vector<VideoFrame> out;
  for_each_video_frame(s, [&](std::size_t k, VideoFrame& f) {
    EXPECT_EQ(k, out.size());
    out.push_back(std::move(f));
    return stop_after == 0 || out.size() < stop_after;
  });
  return out;
}

void expect_same_frames(const std::vector<VideoFrame>& a, const std::vector<VideoFrame>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].time, b[k].time) << what << " frame " << k;
    EXPECT_TRUE(a[k].image.data == b[k].image.data) << what << " frame " << k;
  }
}

}  // namespace

// Frame by frame is the whole decode, exactly: at the corpus' rate, at twice it, at another
// rate, with frame times that vary (a gap, times going back), and stopped early.
TEST(MediaPolicy, FrameByFrameGivesTheWholeDecodesFrames) {
  const MediaSource grid(mini_video("bbaf3s"));
  expect_same_frames(frame_by_frame(grid), decode_video(grid).frames, "grid");
  const auto dir = temp_dir("frames");
  std::vector<RgbImage> images;
  for (auto& f : decode_video(grid).frames) images.push_back(std::move(f.image));
  images.resize(30);
  for (double fps : {50.0, 30.0, 60.0}) {
    const auto path = dir / ("at" + std::to_string(static_cast<int>(fps)) + ".mp4");
    write_mp4(path, images, fps, nullptr);
    expect_same_frames(frame_by_frame(path), decode_video(path).frames, path.filename().string());
  }
  auto uneven = regular_ms(25);
  for (int t : regular_ms(20, 30, 1500)) uneven.push_back(t);  // a gap, then 30 fps
  uneven[5] = 100;                                               // a time going back
  const MediaSource vfr = flv({uneven, 0});
  expect_same_frames(frame_by_frame(vfr), decode_video(vfr).frames, "variable rate");
  const auto first = frame_by_frame(grid, 3);
  ASSERT_EQ(first.size(), 3u);
  EXPECT_TRUE(first[0].image.data == first_video_frame(grid).data);
  EXPECT_EQ(input_error([&] { frame_by_frame(flv({{}, 0}, "empty.flv")); }).rfind("empty.flv: ", 0), 0u);
}

TEST(ScaleImage, KeepsAFlatImageFlatAndRefusesBadSizes) {
  RgbImage flat;
  flat.width = 8;
  flat.height = 6;
  flat.data.assign(8 * 6 * 3, 0);
  for (std::size_t i = 0; i < flat.data.size(); i += 3) flat.data[i] = 200, flat.data[i + 1] = 100, flat.data[i + 2] = 50;
  const RgbImage big = scale_image(flat, 20, 15);
  ASSERT_EQ(big.width, 20);
  ASSERT_EQ(big.height, 15);
  for (int y = 0; y < 15; ++y)
    for (int x = 0; x < 20; ++x) {
      EXPECT_NEAR(big.pixel(x, y)[0], 200, 2);
      EXPECT_NEAR(big.pixel(x, y)[2], 50, 2);
    }
  EXPECT_THROW(scale_image(flat, 0, 5), std::invalid_argument);
  flat.data.pop_back();
  EXPECT_THROW(scale_image(flat, 4, 4), std::invalid_argument);
}
