// Whether a video's face is the model's speaker's: s1's unseen videos are animated without a
// word; the same videos mirrored, recoloured or stretched are animated with a warning, or
// refused with strict_face. The small model (6 sentences, coarse texture) and the embedded
// corpus' test sentences; the threshold's margin was chosen on the shared corpus' validation
// videos (docs/reliability.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "media/media.hpp"
#include "pipeline/animator.hpp"
#include "small_model.hpp"
#include "test_paths.hpp"

using namespace talkhead;
using namespace talkhead::test;

namespace {

const Animator& animator() {
  static const Animator a(small_model());
  return a;
}

LabelSource labels_of(const std::string& name) {
  return LabelSource::from_file(mini_corpus() / "align" / (name + ".align"));
}

// The sentence's video with every frame changed by `change(frame, x, y, out)`, and its audio.
std::filesystem::path altered(const std::string& name, const std::string& how,
                              const std::function<void(const RgbImage&, int, int, std::uint8_t*)>& change) {
  const auto media = mini_video(name);
  Video v = decode_video(media);
  std::vector<RgbImage> frames;
  for (const auto& f : v.frames) {
    RgbImage out = f.image;
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) change(f.image, x, y, out.pixel(x, y));
    frames.push_back(std::move(out));
  }
  const Audio audio = decode_audio(media);
  const auto path = temp_dir("face-check") / (name + "-" + how + ".mp4");
  write_mp4(path, frames, kFrameRate, &audio);
  return path;
}

AnimateOptions quick() {
  AnimateOptions o;
  o.method = "window-regression";
  o.render = false;
  return o;
}

bool warned_about_the_face(const Animation& a) {
  return std::any_of(a.warnings.begin(), a.warnings.end(),
                     [](const std::string& w) { return w.find("does not look like the model's speaker") != std::string::npos; });
}

}  // namespace

TEST(FaceCheck, TheModelKeepsItsTrainingFitsAndAThresholdBelowThem) {
  const auto& psnr = small_model().training_fit_psnr();
  ASSERT_EQ(psnr.size(), 6u);
  EXPECT_TRUE(std::is_sorted(psnr.begin(), psnr.end()));
  ASSERT_TRUE(small_model().face_psnr_threshold());
  EXPECT_DOUBLE_EQ(*small_model().face_psnr_threshold(), psnr[0] - TalkingHeadModel::kFaceMarginDb);
  EXPECT_GT(psnr[0], 30.0);  // the speaker's own videos fit well
}

TEST(FaceCheck, UnseenVideosOfTheSpeakerAreNotWarnedAbout) {
  for (const std::string name : {"sbbn6n", "sbwh9a", "sgwqzp"}) {
    const Animation a = animator().animate(mini_video(name), labels_of(name), quick());
    ASSERT_TRUE(a.truth) << name;
    EXPECT_GT(a.truth->psnr_db, *small_model().face_psnr_threshold()) << name;
    EXPECT_TRUE(a.warnings.empty()) << name << ": " << (a.warnings.empty() ? "" : a.warnings[0]);
  }
}

TEST(FaceCheck, MirroredRecolouredAndStretchedFacesAreWarnedAboutOrRefused) {
  const std::string name = "sbbn6n";
  const std::vector<std::pair<std::string, std::function<void(const RgbImage&, int, int, std::uint8_t*)>>> changes = {
      {"mirrored", [](const RgbImage& f, int x, int y, std::uint8_t* out) { std::copy_n(f.pixel(f.width - 1 - x, y), 3, out); }},
      {"recoloured",
       [](const RgbImage& f, int x, int y, std::uint8_t* out) {
         const auto* p = f.pixel(x, y);
         out[0] = p[2];
         out[2] = p[0];
       }},
      {"stretched",
       [](const RgbImage& f, int x, int y, std::uint8_t* out) {
         const int from = std::clamp(static_cast<int>(f.width / 2 + (x - f.width / 2) / 1.25), 0, f.width - 1);
         std::copy_n(f.pixel(from, y), 3, out);
       }},
  };
  for (const auto& [how, change] : changes) {
    const auto video = altered(name, how, change);
    const Animation a = animator().animate(video, labels_of(name), quick());
    ASSERT_TRUE(a.truth) << how;
    EXPECT_LT(a.truth->psnr_db, *small_model().face_psnr_threshold()) << how;
    EXPECT_TRUE(warned_about_the_face(a)) << how;
    AnimateOptions strict = quick();
    strict.strict_face = true;
    try {
      animator().animate(video, labels_of(name), strict);
      ADD_FAILURE() << how << ": not refused";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), video.string());
      EXPECT_NE(e.problem().find("refused (--strict-face)"), std::string::npos) << e.what();
    }
  }
}

// The fits travel in the model file (version 8); a version-7 file, which has none, still
// loads and animates without the check.
TEST(FaceCheck, TheFitsAreSavedAndAVersion7FileLoadsWithoutThem) {
  const auto dir = temp_dir("face-check-file");
  small_model().save(dir / "m.thm");
  const TalkingHeadModel loaded = TalkingHeadModel::load(dir / "m.thm");
  EXPECT_EQ(loaded.training_fit_psnr(), small_model().training_fit_psnr());

  // Version 7's bytes: the record without its last three fields (the voice profile, empty for
  // this model trained without validation: three empty matrices and two doubles; the library
  // versions, as a length and JSON text; the fits: rows, cols, 6 doubles).
  std::ifstream in(dir / "m.thm", std::ios::binary);
  const std::string v8((std::istreambuf_iterator<char>(in)), {});
  std::uint64_t size;
  std::memcpy(&size, v8.data() + 12, 8);
  const std::size_t versions = 8 + nlohmann::json(small_model().built_with()).dump().size();
  EXPECT_FALSE(small_model().built_with().empty());
  EXPECT_TRUE(small_model().voice_profile().empty());
  const std::size_t voice = 3 * 16 + 2 * 8;
  const std::string payload = v8.substr(20, size - voice - versions - (16 + 6 * 8));
  std::string v7;
  const char magic[8] = {'T', 'H', 'M', 'O', 'D', 'E', 'L', '\0'};
  write_record(v7, magic, 7, payload);
  v7 += v8.substr(20 + size + 8);
  const TalkingHeadModel old = TalkingHeadModel::read(v7, "v7.thm");
  EXPECT_TRUE(old.training_fit_psnr().empty());
  EXPECT_FALSE(old.face_psnr_threshold());
  EXPECT_EQ(old.methods(), small_model().methods());
}
