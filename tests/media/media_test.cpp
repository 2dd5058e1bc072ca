#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/error.hpp"
#include "media/media.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(DecodeVideo, GridFileHas75FramesOf360x288) {
  Video v = decode_video(test::mini_video("bbaf3s"));
  EXPECT_EQ(v.frames.size(), 75u);
  EXPECT_EQ(v.width, 360);
  EXPECT_EQ(v.height, 288);
  EXPECT_NEAR(v.source_fps, 25.0, 1e-6);
  EXPECT_NEAR(v.frames[10].time, 0.4, 1e-3);
  // frontal face on a blue background: the corner pixel is bluish
  const auto* px = v.frames[0].image.pixel(5, 5);
  EXPECT_GT(px[2], px[0]);
}

TEST(DecodeVideo, ShortGridFileHas74Frames) {
  EXPECT_EQ(decode_video(test::mini_video("lrae3s"), {25.0, false}).frames.size(), 74u);
}

TEST(DecodeAudio, GridFileIsThreeSecondsMono16k) {
  Audio a = decode_audio(test::mini_video("bbaf3s"));
  EXPECT_EQ(a.sample_rate, 16000);
  EXPECT_NEAR(a.duration(), 3.0, 0.03);
  double energy = 0;
  for (float s : a.samples) energy += s * s;
  EXPECT_GT(energy / a.samples.size(), 1e-6);  // not silent
}

TEST(DecodeAudio, OtherRateIsHonoured) {
  Audio a = decode_audio(test::mini_video("bbaf3s"), 8000);
  EXPECT_NEAR(a.samples.size(), 24000.0, 300.0);
}

TEST(DecodeVideo, FiftyFpsKeepsEveryOtherFrameAndOtherRatesResample) {
  // A 50 fps file made by writing each real frame twice: decoding at 25 fps gives them back once.
  Video src = decode_video(test::mini_video("bbaf3s"));
  std::vector<RgbImage> doubled;
  for (int i = 0; i < 20; ++i) {
    doubled.push_back(src.frames[i].image);
    doubled.push_back(src.frames[i].image);
  }
  auto dir = test::temp_dir("media");
  write_mp4(dir / "fifty.mp4", doubled, 50.0, nullptr);
  Video v = decode_video(dir / "fifty.mp4", {25.0, false});
  EXPECT_NEAR(v.source_fps, 50.0, 0.01);
  EXPECT_EQ(v.frames.size(), 20u);
  // 30 fps for 1 s resamples to 25 frames by nearest timestamp
  std::vector<RgbImage> thirty(30, src.frames[0].image);
  write_mp4(dir / "thirty.mp4", thirty, 30.0, nullptr);
  EXPECT_EQ(decode_video(dir / "thirty.mp4", {25.0, false}).frames.size(), 25u);
}

TEST(WriteMp4, RoundTripKeepsFramesDurationAndAudio) {
  Video src = decode_video(test::mini_video("bbaf3s"));
  Audio audio = decode_audio(test::mini_video("bbaf3s"));
  std::vector<RgbImage> frames;
  for (auto& f : src.frames) frames.push_back(f.image);
  auto dir = test::temp_dir("media");
  auto out = dir / "out.mp4";
  write_mp4(out, frames, 25.0, &audio);
  Video back = decode_video(out);
  EXPECT_EQ(back.frames.size(), 75u);
  EXPECT_EQ(back.width, 360);
  EXPECT_EQ(back.height, 288);
  EXPECT_TRUE(has_audio_stream(out));
  Audio a2 = decode_audio(out);
  EXPECT_NEAR(a2.duration(), 3.0, 0.1);
  // pixels survive lossy coding closely
  double err = 0;
  const auto& p = src.frames[30].image.data;
  const auto& q = back.frames[30].image.data;
  for (std::size_t i = 0; i < p.size(); ++i) err += std::abs(int(p[i]) - int(q[i]));
  EXPECT_LT(err / p.size(), 6.0);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);  // no temporaries left
}

// Mean absolute difference of two images' RGB bytes (of one size).
double mean_abs_difference(const RgbImage& a, const RgbImage& b) {
  double err = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) err += std::abs(int(a.data[i]) - int(b.data[i]));
  return err / static_cast<double>(a.data.size());
}

// At crf 0 the video is lossless H.264: what comes back differs from what went in only by the
// conversion to yuv420p and back (GRID's frames were yuv420p already); at the default, by the
// coding too. A crf outside x264's range is refused.
TEST(WriteMp4, CrfZeroIsLosslessUpToTheColourConversion) {
  Video src = decode_video(test::mini_video("bbaf3s"));
  std::vector<RgbImage> frames;
  for (std::size_t k = 20; k < 30; ++k) frames.push_back(src.frames[k].image);
  auto dir = test::temp_dir("media");
  write_mp4(dir / "lossless.mp4", frames, 25.0, nullptr, 0);
  write_mp4(dir / "default.mp4", frames, 25.0, nullptr);
  const Video lossless = decode_video(dir / "lossless.mp4"), lossy = decode_video(dir / "default.mp4");
  ASSERT_EQ(lossless.frames.size(), frames.size());
  ASSERT_EQ(lossy.frames.size(), frames.size());
  double lossless_error = 0, lossy_error = 0;  // over every frame
  for (std::size_t k = 0; k < frames.size(); ++k) {
    ASSERT_EQ(lossless.frames[k].image.data.size(), frames[k].data.size());
    ASSERT_EQ(lossy.frames[k].image.data.size(), frames[k].data.size());
    lossless_error = std::max(lossless_error, mean_abs_difference(frames[k], lossless.frames[k].image));
    lossy_error = std::max(lossy_error, mean_abs_difference(frames[k], lossy.frames[k].image));
  }
  EXPECT_LT(lossless_error, 1.5);
  EXPECT_GT(lossy_error, 1.5 * lossless_error);
  EXPECT_GT(std::filesystem::file_size(dir / "lossless.mp4"), 3 * std::filesystem::file_size(dir / "default.mp4"));
  EXPECT_THROW(write_mp4(dir / "bad.mp4", frames, 25.0, nullptr, 52), std::invalid_argument);
  EXPECT_THROW(write_mp4(dir / "bad.mp4", frames, 25.0, nullptr, -1), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.mp4"));
}

TEST(WriteMp4, OddSizesArePadded) {
  RgbImage img{35, 21, std::vector<std::uint8_t>(35 * 21 * 3, 128)};
  auto dir = test::temp_dir("media");
  write_mp4(dir / "odd.mp4", {img, img, img}, 25.0, nullptr);
  Video v = decode_video(dir / "odd.mp4");
  EXPECT_EQ(v.frames.size(), 3u);
  EXPECT_EQ(v.width, 36);
}

class BadMedia : public ::testing::Test {
 protected:
  std::filesystem::path dir = test::temp_dir("media");
  std::filesystem::path make(const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return dir / name;
  }
  void expect_error(const std::filesystem::path& p) {
    try {
      decode_audio(p);
      FAIL() << "no error for " << p;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
};

TEST_F(BadMedia, MissingEmptyAndGarbageFilesAreErrors) {
  expect_error(dir / "missing.mpg");
  expect_error(make("empty.mpg", ""));
  expect_error(make("text.mp4", "this is not a video\n"));
  expect_error(dir);
}

TEST_F(BadMedia, TruncatedFileIsErrorOrShorter) {
  std::ifstream in(test::mini_video("bbaf3s"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  auto p = make("cut.mpg", bytes.substr(0, 2000));
  // A cut MPEG stream either fails or decodes to far fewer frames; never a crash.
  try {
    Video v = decode_video(p);
    EXPECT_LT(v.frames.size(), 75u);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
  }
}

TEST_F(BadMedia, VideoWithoutAudioIsAudioError) {
  RgbImage img{16, 16, std::vector<std::uint8_t>(16 * 16 * 3, 10)};
  auto p = dir / "silent.mp4";
  write_mp4(p, {img, img}, 25.0, nullptr);
  EXPECT_FALSE(has_audio_stream(p));
  try {
    decode_audio(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no decodable audio"), std::string::npos);
  }
}

// The streaming reader hands out decode_audio's samples, whatever the pieces asked for.
TEST(AudioReader, PiecesOfAnySizeAreTheWholeDecode) {
  const auto media = test::mini_video("bbaf3s");
  for (int rate : {16000, 8000}) {
    const Audio whole = decode_audio(media, rate);
    AudioReader reader(media, rate);
    EXPECT_EQ(reader.sample_rate(), rate);
    EXPECT_NEAR(reader.expected_seconds(), whole.duration(), 0.1);
    std::vector<float> got, piece(4096);
    std::size_t ask = 1;
    while (const std::size_t n = reader.read(piece.data(), ask)) {
      ASSERT_LE(n, ask);
      got.insert(got.end(), piece.begin(), piece.begin() + static_cast<std::ptrdiff_t>(n));
      if (n < ask) {  // fewer only at the end
        EXPECT_EQ(reader.read(piece.data(), 7), 0u);
        break;
      }
      ask = ask * 3 % 4093 + 1;
    }
    EXPECT_EQ(got, whole.samples) << rate;
    AudioReader memory(whole);
    std::vector<float> again(whole.samples.size() + 10);
    EXPECT_EQ(memory.read(again.data(), again.size()), whole.samples.size());
    EXPECT_EQ(memory.read(again.data(), 5), 0u);
  }
}

TEST(WriteMp4, AudioReadAsItIsEncodedGivesTheSameFile) {
  const auto media = test::mini_video("bbaf3s");
  RgbImage img{32, 32, std::vector<std::uint8_t>(32 * 32 * 3, 90)};
  auto frame = [&](std::size_t k) {
    RgbImage f = img;
    f.data[k % f.data.size()] = 255;
    return f;
  };
  auto dir = test::temp_dir("media-stream");
  const Audio audio = decode_audio(media);
  write_mp4(dir / "held.mp4", 75, frame, 25.0, &audio);
  AudioReader reader(media);
  write_mp4(dir / "streamed.mp4", 75, frame, 25.0, &reader);
  std::ifstream a(dir / "held.mp4", std::ios::binary), b(dir / "streamed.mp4", std::ios::binary);
  const std::string held((std::istreambuf_iterator<char>(a)), {}), streamed((std::istreambuf_iterator<char>(b)), {});
  EXPECT_FALSE(held.empty());
  EXPECT_TRUE(held == streamed);
  EXPECT_NEAR(decode_audio(dir / "streamed.mp4").duration(), audio.duration(), 0.1);
}

TEST_F(BadMedia, AudioReaderErrorsNameTheFile) {
  for (const auto& p : {dir / "missing.wav", make("empty.wav", ""), make("text.wav", "not audio\n")}) {
    try {
      AudioReader r(p);
      std::vector<float> s(100);
      r.read(s.data(), s.size());
      ADD_FAILURE() << "no error for " << p;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
    }
  }
}

TEST(StatedMediaSeconds, ReadsTheHeadersLengthWithoutDecoding) {
  const Video src = decode_video(test::mini_video("bbaf3s"));
  const auto dir = test::temp_dir("media-stated");
  std::vector<RgbImage> frames;
  for (int i = 0; i < 50; ++i) frames.push_back(src.frames[i].image);
  write_mp4(dir / "two-seconds.mp4", frames, 25.0, nullptr);
  EXPECT_NEAR(stated_media_seconds(dir / "two-seconds.mp4"), 2.0, 0.05);
  // GRID's MPEG files state either their 3 s or nothing reliable (0), never another length.
  const double grid = stated_media_seconds(test::mini_video("bbaf3s"));
  EXPECT_TRUE(grid == 0 || std::abs(grid - 3.0) < 0.05) << grid;
  EXPECT_THROW(stated_media_seconds(dir / "missing.mp4"), InputError);
}
