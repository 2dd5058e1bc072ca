#include <gtest/gtest.h>


#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "model/filter.hpp"
#include "model/talking_head.hpp"
#include "tiny_model.hpp"
#include "test_paths.hpp"

using namespace talkhead;
using talkhead::test::tiny;

TEST(LowPass, PassesDcRemovesNyquistAndHasNoDelay) {
  Eigen::MatrixXd x(100, 2);
  for (int k = 0; k < 100; ++k) {
    x(k, 0) = 3.0 + ((k % 2) ? 1.0 : -1.0);  // DC plus a Nyquist-rate wiggle
    x(k, 1) = std::sin(2 * M_PI * 1.0 * k / 25.0);  // 1 Hz, far below the cutoff
  }
  Eigen::MatrixXd y = zero_phase_lowpass(x, 4.0, 25.0);
  for (int k = 10; k < 90; ++k) EXPECT_NEAR(y(k, 0), 3.0, 0.02);
  // Zero phase: the 1 Hz sine keeps its peaks where they were.
  for (int k = 10; k < 90; ++k) EXPECT_NEAR(y(k, 1), x(k, 1), 0.03);
  EXPECT_EQ(zero_phase_lowpass(x, 0.0, 25.0), x);
}

TEST(TalkingHead, TrainsSynthesisesAndBeatsAConstant) {
  const auto& t = tiny();
  EXPECT_EQ(t.report.sentences, 10u);
  EXPECT_GT(t.report.trained, 1u);
  EXPECT_EQ(t.report.trained + t.report.fallen_back, t.report.states);
  LandmarkDetector detector;
  for (std::size_t i = 0; i < t.test.size(); ++i) {
    const auto& d = t.test[i];
    for (const char* method : {"ssgpdm-vlmm-optimise", "ssgpdm-vlmm-predict"}) {
      SynthesisResult r = t.model.animate(method, d.audio, d.labels);
      EXPECT_EQ(r.method, method);
      ASSERT_EQ(r.features.rows(), static_cast<Eigen::Index>(d.frames));
      ASSERT_EQ(r.features.cols(), t.model.aam().params());
      EXPECT_TRUE(r.features.allFinite());
      EXPECT_TRUE(r.params.allFinite());
      for (int s : r.model_state) EXPECT_TRUE(t.model.sgpdm(s).size() > 0);
      SentenceFit fit = fit_sentence(t.model.aam(), t.test_media[i], detector);
      SentenceScore score_synth = score(t.model, fit, r.features);
      Eigen::MatrixXd constant = Eigen::MatrixXd::Zero(r.features.rows(), r.features.cols());
      SentenceScore score_const = score(t.model, fit, constant);
      EXPECT_EQ(score_const.cc, 0.0);
      EXPECT_GT(score_synth.cc, score_const.cc + 0.05) << "sentence " << i;
    }
  }
}

