// The library's animator path: media in, parameters, landmarks, frames and files out.
#include "pipeline/animator.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/csv.hpp"
#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "small_model.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

const Animator& animator() {
  static const Animator a(test::small_model());
  return a;
}

std::filesystem::path video(const std::string& name) { return test::mini_corpus() / "video" / (name + ".mpg"); }
LabelSource align(const std::string& name) {
  return LabelSource::from_file(test::mini_corpus() / "align" / (name + ".align"));
}

void write_wav(const std::filesystem::path& path, const Audio& audio) {
  std::ofstream(path, std::ios::binary) << encode_wav(audio);
}

}  // namespace

TEST(Animator, AnimatesAVideoByEveryMethodWithPlacementAndScore) {
  const auto& a = animator();
  for (const auto& method : a.methods()) {
    SCOPED_TRACE(method);
    AnimateOptions o;
    o.method = method;
    // Fitting and rendering the recording once is enough (they do not depend on the method).
    const bool once = method == "dnn-window";
    o.render = o.fit_input_video = once;
    const Animation r = a.animate(video("bbaf3s"), align("bbaf3s"), o);
    EXPECT_EQ(r.method, method);
    EXPECT_EQ(r.chosen_by, "--method");
    EXPECT_EQ(r.labels, LabelOrigin::aligned);
    ASSERT_EQ(r.params.rows(), 75);
    EXPECT_EQ(r.params.cols(), a.model().aam().params());
    EXPECT_TRUE(r.params.allFinite());
    EXPECT_EQ(r.landmarks.rows(), 75);
    EXPECT_EQ(r.landmarks.cols(), 2 * static_cast<Eigen::Index>(r.landmark_ids.size()));
    EXPECT_EQ(r.frames.size(), once ? 75u : 0u);
    EXPECT_EQ(r.truth.has_value(), once);
    // Without the recording's fit, one pose (the model's background) places every frame.
    EXPECT_EQ(r.poses.size(), once ? 75u : 1u);
    if (!once) continue;
    ASSERT_TRUE(r.score.has_value());
    // Landmarks lie on the recording's face: near the fitted lips, in its pixels.
    EXPECT_LT(r.score->lip_rmse_px, 10.0);
    // Its lips against dlib's own points on the recording: this small model's mouth follows
    // the real one's opening a little (0.34 measured; a still mouth scores 0).
    EXPECT_GT(r.score->lips.opening_cc, 0.1);
    EXPECT_TRUE(std::isfinite(r.score->lips.opening_cc_speech));
    EXPECT_TRUE(std::isfinite(r.score->lips.width_cc));
    EXPECT_GT(r.score->lips.lmd_px, 0.0);
    EXPECT_LT(r.score->lips.lmd_px, 5.0);
    // The AAM's fit of the same video is closer to dlib's lips than any synthesis.
    const LipScore ceiling = fit_lips(a.model().aam(), *r.truth, r.input.labels);
    EXPECT_GT(ceiling.opening_cc, r.score->lips.opening_cc);
    EXPECT_GT(ceiling.opening_cc_speech, r.score->lips.opening_cc_speech);
    EXPECT_LT(ceiling.lmd_px, r.score->lips.lmd_px);
  }
}

TEST(Animator, DefaultMethodProgressCancellationAndFiles) {
  const auto& a = animator();
  std::vector<std::pair<std::string, double>> stages;
  AnimateOptions o;
  o.progress = [&](const std::string& stage, double f) {
    stages.emplace_back(stage, f);
    return true;
  };
  const Animation r = a.animate(video("bbaf3s"), align("bbaf3s"), o);
  // No validation scores in this model: the paper's method.
  EXPECT_EQ(r.method, "ssgpdm-vlmm-optimise");
  EXPECT_NE(r.chosen_by.find("paper"), std::string::npos);
  ASSERT_GE(stages.size(), 3u);
  for (std::size_t k = 1; k < stages.size(); ++k) EXPECT_GT(stages[k].second, stages[k - 1].second);
  EXPECT_EQ(stages.back().second, 1.0);

  const auto dir = test::temp_dir("animator");
  const auto written = a.write(r, video("bbaf3s"), dir / "out");
  EXPECT_EQ(written.size(), 6u);
  for (const auto& f : written) EXPECT_GT(std::filesystem::file_size(f), 100u) << f;

  AnimateOptions stop;
  stop.progress = [](const std::string& stage, double) { return stage != "synthesis"; };
  EXPECT_THROW(a.animate(video("bbaf3s"), align("bbaf3s"), stop), Cancelled);
  AnimateOptions unknown;
  unknown.method = "dnn-windw";
  try {
    a.animate(video("bbaf3s"), align("bbaf3s"), unknown);
    ADD_FAILURE() << "an unknown method animated";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "method");
    EXPECT_NE(e.problem().find("dnn-window-audio"), std::string::npos) << e.problem();
  }
  EXPECT_THROW(a.animate(test::mini_corpus() / "video" / "missing.mpg", align("bbaf3s")), InputError);
  // A file where the output directory should be.
  std::ofstream(dir / "file") << "x";
  EXPECT_THROW(a.write(r, video("bbaf3s"), dir / "file"), InputError);
}

// Loading with a warm-up (the dictionary and FFmpeg's libraries load beside the
// model) loads the same animator; a dictionary that cannot be read does not fail the load
// but the first line that needs it, which names the file.
TEST(Animator, LoadingWithAWarmUpLeavesErrorsToFirstUse) {
  const auto dir = test::temp_dir("animator-load");
  animator().model().save(dir / "m.thm");
  FrontEndOptions missing;
  missing.labeler.dictionary = dir / "missing.dict";
  const Animator warmed = Animator::load(dir / "m.thm", missing);
  const Animator plain = Animator::load(dir / "m.thm");
  EXPECT_EQ(warmed.methods(), plain.methods());
  const LabelSource words{LabelSource::Kind::transcript, "bin blue at f three soon"};
  EXPECT_EQ(warmed.animate(video("bbaf3s"), words).params, plain.animate(video("bbaf3s"), words).params);
  AnimateOptions o;
  o.frontend = missing;
  try {
    warmed.animate(video("bbaf3s"), words, o);
    ADD_FAILURE() << "a missing dictionary went unnoticed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.dict"), std::string::npos) << e.what();
  }
}

// speech without video animated a piece at a time gives the tables the whole
// animation gives, by every method: here three sentences one after another (225 frames) in
// pieces of 40, so a window method's margins (up to 14 frames) and the SSGPDM's low-pass
// margins (64) are cut inside the line and reach both ends. Equal to rounding: BLAS sums a
// product's terms in an order that can depend on how many rows it has (measured: 4e-6 of
// dnn-window-audio's float network, 1e-13 of the ridge baselines, 4e-15 of the SSGPDM's).
// A piece without its margin, a run not held to the frame before it, or one frame off,
// differs by the motion itself (each fails this test).
TEST(Animator, AnimatedInPiecesWritesWhatTheWholeAnimationWrites) {
  const auto& a = animator();
  const auto dir = test::temp_dir("animator-pieces");
  const auto wav = dir / "three.wav";
  Audio three;
  three.sample_rate = 16000;
  for (const char* name : {"bbaf3s", "bbal6n", "bbal8p"}) {
    const Audio one = decode_audio(video(name), 16000);
    three.samples.insert(three.samples.end(), one.samples.begin(), one.samples.end());
  }
  write_wav(wav, three);
  const LabelSource words{LabelSource::Kind::transcript,
                          "bin blue at f three soon bin blue at l six now bin blue at l eight please"};
  for (const auto& method : a.methods()) {
    SCOPED_TRACE(method);
    AnimateOptions o;
    o.method = method;
    o.render = false;
    const Animation whole = a.animate(wav, words, o);
    a.write(whole, wav, dir / method / "whole");
    o.piece_frames = 40;
    const AnimationSummary s = a.animate_to(wav, words, o, dir / method / "pieces");
    EXPECT_TRUE(s.in_pieces);
    EXPECT_EQ(s.method, method);
    EXPECT_EQ(s.frames, static_cast<std::size_t>(whole.params.rows()));
    EXPECT_GT(s.frames, 200u);
    EXPECT_EQ(s.unseen_phone_frames, whole.synthesis.unseen_phone_frames);
    ASSERT_EQ(s.written.size(), 3u);
    for (const char* f : {"params.csv", "landmarks.csv"}) {
      const CsvTable w = read_csv(dir / method / "whole" / f), p = read_csv(dir / method / "pieces" / f);
      EXPECT_EQ(w.header, p.header);
      ASSERT_EQ(w.values.rows(), p.values.rows()) << f;
      ASSERT_EQ(w.values.cols(), p.values.cols()) << f;
      // The networks compute in float; everything else in double (the SSGPDM's pieces: 4e-15).
      const double scale = w.values.cwiseAbs().maxCoeff(), rounding = method.rfind("dnn", 0) == 0 ? 1e-5 : 1e-10;
      EXPECT_LE((w.values - p.values).cwiseAbs().maxCoeff(), rounding * scale) << f;
    }
    // The state column (VLMM states from the labels before each piece, not only its margin).
    const CsvTable w = read_csv(dir / method / "whole" / "params.csv"), p = read_csv(dir / method / "pieces" / "params.csv");
    EXPECT_EQ(w.values.col(w.column("state")), p.values.col(p.column("state")));
    EXPECT_GT(std::filesystem::file_size(dir / method / "pieces" / "video.mp4"), 1000u);
  }
  // A video input goes the whole way, through animate() and write().
  AnimateOptions o;
  o.method = "mean-face";
  const AnimationSummary v = a.animate_to(video("bbaf3s"), align("bbaf3s"), o, dir / "video");
  EXPECT_FALSE(v.in_pieces);
  EXPECT_TRUE(v.score.has_value());
  EXPECT_EQ(v.written.size(), 6u);
}

// Bad input before any work leaves no directory; a line stopped midway leaves no file.
TEST(Animator, AnimatedInPiecesFailsWithNothingHalfWritten) {
  const auto& a = animator();
  const auto dir = test::temp_dir("animator-pieces-bad");
  const auto wav = dir / "bbaf3s.wav";
  write_wav(wav, decode_audio(video("bbaf3s"), 16000));
  AnimateOptions unknown;
  unknown.method = "dnn-windw";
  EXPECT_THROW(a.animate_to(wav, align("bbaf3s"), unknown, dir / "unknown"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "unknown"));
  const LabelSource bad_word{LabelSource::Kind::transcript, "bin blue qzxv"};
  try {
    a.animate_to(wav, bad_word, {}, dir / "word");
    ADD_FAILURE() << "a word missing from the dictionary animated";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("qzxv"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "word"));
  EXPECT_THROW(a.animate_to(dir / "missing.wav", align("bbaf3s"), {}, dir / "missing"), InputError);
  std::ofstream(dir / "file") << "x";
  EXPECT_THROW(a.animate_to(wav, align("bbaf3s"), {}, dir / "file"), InputError);
  AnimateOptions stop;
  stop.method = "dnn-window";
  stop.piece_frames = 20;
  stop.progress = [](const std::string& stage, double f) { return stage != "synthesis" || f < 0.5; };
  EXPECT_THROW(a.animate_to(wav, align("bbaf3s"), stop, dir / "stopped"), Cancelled);
  ASSERT_TRUE(std::filesystem::is_directory(dir / "stopped"));
  EXPECT_TRUE(std::filesystem::is_empty(dir / "stopped"));
}
