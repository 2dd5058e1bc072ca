#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "frontend/visual.hpp"
#include "frontend/mini_aam.hpp"
#include "test_paths.hpp"

using namespace talkhead;
using test::mini_aam;


TEST(Prototypes, FourPerPhoneDeterministicForASeed) {
  Corpus c = scan_corpus(test::mini_corpus());
  std::vector<SentenceFiles> some(c.sentences.begin(), c.sentences.begin() + 5);
  auto data = prepare(some, {}, Cache(), false).sentences;
  auto a = select_prototypes(data, {});
  EXPECT_EQ(a, select_prototypes(data, {}));
  PrototypeOptions other;
  other.seed = 2;
  EXPECT_NE(a, select_prototypes(data, other));
  std::map<std::string, int> per_phone;
  for (const auto& f : a) per_phone[data[f.sentence].labels[f.frame].phone]++;
  for (const auto& [phone, n] : per_phone) EXPECT_LE(n, 4) << phone;
  EXPECT_EQ(per_phone["SIL"], 4);
  for (auto& d : data) d.labels.clear();
  EXPECT_EQ(select_prototypes(data, {}).size(), 184u);  // no labels: random frames
}

TEST(AppearanceModel, BuildsFitsAndReconstructsGridFrames) {
  const auto& m = mini_aam();
  EXPECT_GE(m.report.prototypes, 40u);
  EXPECT_EQ(m.report.no_face, 0u);
  EXPECT_GT(m.aam.params(), 5);
  EXPECT_LT(m.aam.params(), static_cast<Eigen::Index>(m.report.prototypes));
  // A sentence the model has not seen.
  LandmarkDetector detector;
  SentenceFit fit = fit_sentence(m.aam, test::mini_video("lrae3s"), detector);
  EXPECT_EQ(fit.params.rows(), 74);
  EXPECT_EQ(std::count(fit.failed.begin(), fit.failed.end(), true), 0);
  EXPECT_LT(fit.landmark_rmse, 2.5);
  EXPECT_GT(fit.psnr_db, 26.0);
  EXPECT_TRUE(fit.params.allFinite());
  ASSERT_EQ(fit.landmarks68[0].rows(), 68);
}

TEST(AppearanceModel, SearchNeverWorsensTheProjection) {
  const auto& m = mini_aam();
  LandmarkDetector detector;
  Video v = decode_video(test::mini_video("lrae3s"), {25.0, true});
  for (int k : {10, 40}) {
    const auto& im = v.frames[k].image;
    auto marks = detector.detect(im);
    ASSERT_TRUE(marks);
    AamFit start = m.aam.project(im, m.aam.points().select(*marks));
    // Knock the start off by a few pixels: the search must bring the residual back down.
    start.pose.tx += 3;
    start.pose.ty -= 2;
    AamFit fitted = m.aam.search(im, start);
    EXPECT_GE(fitted.iterations, 1);
    start.texture_rms = -1;
    EXPECT_LT(m.aam.psnr(im, start), m.aam.psnr(im, fitted));
  }
}

TEST(AppearanceModel, SaveLoadRoundTripAndDamagedFiles) {
  const auto& m = mini_aam();
  auto dir = test::temp_dir("aam-file");
  m.aam.save(dir / "face.aam");
  AppearanceModel back = AppearanceModel::load(dir / "face.aam");
  Eigen::VectorXd c = Eigen::VectorXd::Zero(m.aam.params());
  c[0] = m.aam.param_sd()[0];
  EXPECT_EQ(back.texture_of(c), m.aam.texture_of(c));
  EXPECT_EQ(back.shape_of(c), m.aam.shape_of(c));
  std::string bytes;
  {
    std::ifstream in(dir / "face.aam", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto expect_bad = [&](const std::string& name, const std::string& content, const std::string& what) {
    std::ofstream(dir / name, std::ios::binary) << content;
    try {
      AppearanceModel::load(dir / name);
      ADD_FAILURE() << name << " loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_bad("empty.aam", "", "bad magic");
  expect_bad("half.aam", bytes.substr(0, bytes.size() / 2), "truncated");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  expect_bad("flipped.aam", flipped, "checksum");
  expect_bad("text.aam", "this is not a model at all, just text", "bad magic");
}

TEST(AppearanceModel, FacelessFramesAreFilledAndAFacelessSentenceIsAnError) {
  const auto& m = mini_aam();
  LandmarkDetector detector;
  Video v = decode_video(test::mini_video("lrae3s"), {25.0, true});
  std::vector<RgbImage> frames;
  for (int k = 0; k < 6; ++k) frames.push_back(v.frames[k].image);
  RgbImage blank = frames[0];
  std::fill(blank.data.begin(), blank.data.end(), 40);
  frames[0] = blank;  // no face before the first detection
  frames[3] = blank;  // tracking would follow a blank: detection must notice
  SentenceFit fit = fit_frames(m.aam, frames, detector, "six-frames");
  EXPECT_TRUE(fit.failed[0]);
  EXPECT_FALSE(fit.failed[1]);
  EXPECT_TRUE(fit.failed[3]);
  EXPECT_EQ(fit.params.row(0), fit.params.row(1));  // filled from the nearest fitted frame
  EXPECT_EQ(fit.params.row(3), fit.params.row(2));
  std::vector<RgbImage> none(3, blank);
  try {
    fit_frames(m.aam, none, detector, "blank.mp4");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blank.mp4: no face"), std::string::npos);
  }
}

TEST(PoseNormalisation, SubtractsTheSequenceMean) {
  Eigen::MatrixXd p(3, 2);
  p << 1, 10, 2, 20, 3, 30;
  Eigen::RowVectorXd mean = normalise_pose(p);
  EXPECT_EQ(mean, Eigen::RowVector2d(2, 20));
  EXPECT_NEAR(p.colwise().sum().norm(), 0, 1e-12);
}

// one detector per thread lives across sentences, so a sentence's fit must
// not depend on what that detector saw before (dlib keeps scratch buffers, not results), and a
// fit read back from the cache must equal the fit computed.
TEST(AppearanceModel, FitDependsOnTheSentenceAloneAndSurvivesTheCache) {
  const auto& m = mini_aam();
  const auto video = test::mini_video("lrae3s");
  LandmarkDetector fresh;
  SentenceFit a = fit_sentence(m.aam, video, fresh);
  LandmarkDetector used;
  fit_sentence(m.aam, test::mini_video("bbal8p"), used);
  fit_sentence(m.aam, test::mini_video("bgia5a"), used);
  SentenceFit b = fit_sentence(m.aam, video, used);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.failed, b.failed);
  ASSERT_EQ(a.landmarks68.size(), b.landmarks68.size());
  for (std::size_t k = 0; k < a.landmarks68.size(); ++k) EXPECT_EQ(a.landmarks68[k], b.landmarks68[k]) << k;
  EXPECT_EQ(a.detections, b.detections);

  const Cache cache(test::temp_dir("fitcache"));
  auto cold = fit_sentences(m.aam, {video}, cache);
  auto warm = fit_sentences(m.aam, {video}, cache);
  EXPECT_EQ(cold[0].params, a.params);
  EXPECT_EQ(warm[0].params, a.params);
  EXPECT_EQ(warm[0].failed, a.failed);
  EXPECT_EQ(warm[0].landmark_rmse, a.landmark_rmse);
  for (std::size_t k = 0; k < a.landmarks68.size(); ++k) EXPECT_EQ(warm[0].landmarks68[k], a.landmarks68[k]) << k;
}

// The fit reads its video a frame at a time; the frames all in memory give the same bytes.
std::vector<RgbImage> frames_of(const char* name) {
  std::vector<RgbImage> out;
  for (auto& f : decode_video(test::mini_video(name)).frames) out.push_back(std::move(f.image));
  return out;
}

TEST(AppearanceModel, AFitReadFrameByFrameEqualsTheFitOfTheWholeDecode) {
  const auto& m = mini_aam();
  LandmarkDetector a, b;
  EXPECT_EQ(serialise_fit(fit_sentence(m.aam, test::mini_video("lrae3s"), a)),
            serialise_fit(fit_frames(m.aam, frames_of("lrae3s"), b, "x")));
}

// prii9a's first 12 frames hold no face the detector finds (their picture is not yet the
// speaker's: a fit tracked into them has 10 times the usual error).
constexpr std::size_t kUndetectedFrames = 12;

// A take fitted a block of kRedetectFrames frames per thread gives the serial fit's bytes, for
// any thread count, with a block whose first frame's fresh detection finds no face, so that its
// fit must go on from the track of the block before, as the serial one does.
TEST(AppearanceModel, ATakeFittedInBlocksOnThreadsEqualsTheSerialFit) {
  const auto& m = mini_aam();
  const std::vector<RgbImage> block = frames_of("bbal8p"), last = frames_of("bgia5a");
  ASSERT_EQ(block.size(), kRedetectFrames);
  std::vector<RgbImage> frames;
  for (int b = 0; b < 3; ++b) frames.insert(frames.end(), block.begin(), block.end());
  frames.insert(frames.end(), last.begin(), last.end());
  // A checkerboard of +-2 grey levels more each frame from frame 140 to 150, the third block's
  // first, then less again: at 150 it hides the face from the detector, not from the track,
  // whose error rose with it a little at a time.
  for (std::size_t k = 2 * kRedetectFrames - 10; k < 2 * kRedetectFrames + 10; ++k) {
    const int amplitude = 2 * (10 - std::abs(static_cast<int>(k) - static_cast<int>(2 * kRedetectFrames)));
    for (int y = 0; y < frames[k].height; ++y)
      for (int x = 0; x < frames[k].width; ++x)
        for (int c = 0; c < 3; ++c) {
          std::uint8_t& v = frames[k].pixel(x, y)[c];
          v = static_cast<std::uint8_t>(std::clamp(v + ((x / 4 + y / 4) % 2 ? amplitude : -amplitude), 0, 255));
        }
  }
  const auto dir = test::temp_dir("blocks");
  write_mp4(dir / "take.mp4", frames, 25.0, nullptr, 0);  // lossless: the checkerboard as drawn
  LandmarkDetector detector;
  const SentenceFit serial = fit_sentence(m.aam, dir / "take.mp4", detector);
  ASSERT_EQ(serial.params.rows(), static_cast<Eigen::Index>(frames.size()));
  EXPECT_FALSE(serial.failed[2 * kRedetectFrames]);  // fitted from the track
  {  // ... where a fitter started afresh at the block finds no face: the case the refit covers
    FrameFitter fresh(m.aam, detector, "block 3");
    fresh.add(decode_video(dir / "take.mp4").frames[2 * kRedetectFrames].image);
    ASSERT_TRUE(fresh.first_detection_failed());
  }
  const std::string expected = serialise_fit(serial);
  for (int threads : {1, 2, 3})
    EXPECT_TRUE(serialise_fit(fit_sentence_in_blocks(m.aam, dir / "take.mp4", threads)) == expected)
        << threads << " threads";
  // A cached fit of one video comes from the blocks: the same bytes.
  EXPECT_TRUE(serialise_fit(fit_sentences(m.aam, {dir / "take.mp4"}, Cache())[0]) == expected);
}

// A jump cut onto a face the scheduled detection misses: tracked from the face before the
// cut, the box slid down the picture a frame at a time (measured: up to 90 px off in a GRID
// take, the fit's error 8 times the frame before's). The track is taken as lost, and the face
// is found as in the sentence fitted alone: the same frames without a face, the same points.
TEST(AppearanceModel, ATrackAcrossAJumpCutIsDroppedAndTheFaceFoundAsAlone) {
  const auto& m = mini_aam();
  const std::vector<RgbImage> before = frames_of("lrae3s"), face = frames_of("prii9a");
  std::vector<RgbImage> take = before;
  take.resize(kRedetectFrames, before.back());  // so that prii9a's frame 0 is a scheduled detection
  take.insert(take.end(), face.begin(), face.end());
  LandmarkDetector a, b;
  {  // only the rise of the error tells this track is lost: it stays under the ceiling
    FrameFitter before_cut(m.aam, b, "take");
    for (std::size_t k = 0; k < kRedetectFrames; ++k) before_cut.add(take[k]);
    ASSERT_TRUE(before_cut.track().has_value());
    const RgbImage& cut = take[kRedetectFrames];
    const Shape tracked = b.track(cut, before_cut.track()->points);
    const double error = m.aam.search(cut, m.aam.project(cut, m.aam.points().select(tracked))).texture_rms;
    EXPECT_LT(error, kLostTrackCeiling);
    EXPECT_GT(error, std::max(kLostTrackFloor, kLostTrackRatio * before_cut.track()->texture_rms));
  }
  const SentenceFit alone = fit_frames(m.aam, face, a, "prii9a");
  const SentenceFit joined = fit_frames(m.aam, take, b, "take");
  for (std::size_t k = 0; k < kUndetectedFrames; ++k) ASSERT_TRUE(alone.failed[k]) << k;
  double worst = 0;
  for (std::size_t k = 0; k < face.size(); ++k) {
    ASSERT_EQ(joined.failed[kRedetectFrames + k], alone.failed[k]) << "frame " << k;
    if (!alone.failed[k])
      worst = std::max(worst, (joined.landmarks68[kRedetectFrames + k] - alone.landmarks68[k]).rowwise().norm().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9);
}
