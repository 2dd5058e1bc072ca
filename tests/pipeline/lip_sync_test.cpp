// Lip sync from an animation: controls, cues, visemes and the export files.
#include "pipeline/animator.hpp"
#include "pipeline/lip_sync.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/csv.hpp"
#include "core/error.hpp"
#include "small_model.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

const Animator& animator() {
  static const Animator a(test::small_model());
  return a;
}

const std::filesystem::path kVideo = test::mini_corpus() / "video" / "bbaf3s.mpg";
LabelSource aligned() { return LabelSource::from_file(test::mini_corpus() / "align" / "bbaf3s.align"); }

Animation animation() {
  AnimateOptions o;
  o.method = "phone-regression";
  o.render = false;
  o.fit_input_video = false;
  return animator().animate(kVideo, aligned(), o);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(LipSync, FromAnAnimationCoversTheAudioAndFollowsTheMouth) {
  const Animation a = animation();
  const LipSync s = lip_sync_of_animation(a, animator().model(), speaker_mouth_range(animator().model()));
  ASSERT_EQ(s.controls.rows(), 75);
  EXPECT_EQ(s.controls.cols(), kMouthControls);
  EXPECT_EQ(s.arkit.cols(), static_cast<Eigen::Index>(arkit_names().size()));
  EXPECT_EQ(s.visemes.rows(), 75);
  EXPECT_GE(std::min(s.controls.minCoeff(), s.arkit.minCoeff()), 0.0);
  EXPECT_LE(std::max(s.controls.maxCoeff(), s.arkit.maxCoeff()), 1.0);
  for (Eigen::Index k = 0; k < 75; ++k) EXPECT_NEAR(s.visemes.row(k).sum(), 1.0, 1e-9);
  EXPECT_NEAR(s.seconds, 3.0, 0.05);
  for (const auto* cues : {&s.track.mouth}) {
    EXPECT_EQ(cues->front().start, 0.0);
    EXPECT_EQ(cues->back().end, s.seconds);
    for (std::size_t k = 1; k < cues->size(); ++k) EXPECT_EQ((*cues)[k].start, (*cues)[k - 1].end);
  }
  EXPECT_EQ(s.track.visemes.back().end, s.seconds);
  // The synthesised lips are more open while he speaks than in the silences around it.
  double speech = 0, silence = 0;
  int n_speech = 0, n_silence = 0;
  for (Eigen::Index k = 0; k < 75; ++k)
    if (a.input.labels[k].phone == "SIL") silence += s.controls(k, kLipOpening), ++n_silence;
    else speech += s.controls(k, kLipOpening), ++n_speech;
  ASSERT_GT(n_silence, 0);
  EXPECT_GT(speech / n_speech, silence / n_silence + 0.1);
}

TEST(LipSync, ExportsEveryFormatAndWritesNothingOnABadRequest) {
  const LipSync s = lip_sync_of_animation(animation(), animator().model(), speaker_mouth_range(animator().model()));
  const auto dir = test::temp_dir("lip-sync");
  ExportOptions o;
  o.names = parse_exports("all");
  const auto written = write_exports(s, o, kVideo, dir / "out");
  EXPECT_EQ(written.size(), 7u);
  for (const char* f : {"cues.tsv", "cues.json", "cues.xml", "cues.dat", "cues.visemes.json", "mouth.csv", "mouth.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  const auto mouth = nlohmann::json::parse(slurp(dir / "out" / "mouth.json"));
  EXPECT_EQ(mouth["frames"], 75);
  EXPECT_EQ(mouth["arkit"]["jawOpen"].size(), 75u);
  EXPECT_EQ(mouth["visemes"]["PP"].size(), 75u);
  const CsvTable csv = read_csv(dir / "out" / "mouth.csv");
  EXPECT_EQ(csv.values.rows(), 75);
  EXPECT_EQ(csv.header, mouth_columns());
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "out" / "cues.visemes.json"))["vtimes"][0], 0);

  EXPECT_EQ(parse_exports("tsv, mouth,tsv"), (std::vector<std::string>{"tsv", "mouth"}));
  EXPECT_THROW(parse_exports("tsv,yaml"), InputError);
  EXPECT_THROW(parse_exports(""), InputError);
  // Mouth controls need a model: from phones alone nothing is written.
  const LipSync phones = lip_sync_of_media(kVideo, aligned());
  EXPECT_EQ(phones.controls.rows(), 0);
  o.names = {"tsv", "mouth"};
  EXPECT_THROW(write_exports(phones, o, kVideo, dir / "phones"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "phones"));
  o.names = {"tsv"};
  o.dat_fps = 0;
  EXPECT_THROW(write_exports(phones, o, kVideo, dir / "phones"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "phones"));
}
