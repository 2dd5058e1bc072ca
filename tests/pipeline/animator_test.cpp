// The library's animator path: media in, parameters, landmarks, frames and files out.
#include "pipeline/animator.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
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

// Loading with a warm-up (issue 19: the dictionary and FFmpeg's libraries load beside the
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
