// Metrics against answers worked out by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "metrics/metrics.hpp"

using namespace talkhead;

TEST(Metrics, CorrelationPerParameterWithKnownAnswers) {
  Eigen::MatrixXd truth(4, 3), synth(4, 3);
  truth << 1, 1, 5, 2, 0, 5, 3, 1, 5, 4, 0, 5;
  synth << 2, 0, 1, 4, 1, 2, 6, 0, 3, 8, 1, 4;  // col 0: 2x truth; col 1: 1 - truth; col 2: truth constant
  Eigen::VectorXd r = correlation_by_param(synth, truth);
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_NEAR(r[1], -1.0, 1e-12);
  EXPECT_EQ(r[2], 0.0);
  EXPECT_NEAR(mean_correlation(synth, truth), 0.0, 1e-12);
  EXPECT_NEAR(mse(synth, synth), 0.0, 0.0);
}

TEST(Metrics, CorrelationOverSelectedFrames) {
  Eigen::MatrixXd truth(6, 1), synth(6, 1);
  truth << 0, 1, 2, 3, 4, 5;
  synth << 0, 1, 2, 3, 2, 1;  // agrees on the first four frames, opposes on the last three
  EXPECT_NEAR(mean_correlation_over(synth, truth, {true, true, true, true, false, false}), 1.0, 1e-12);
  EXPECT_NEAR(mean_correlation_over(synth, truth, {false, false, false, true, true, true}), -1.0, 1e-12);
  EXPECT_TRUE(std::isnan(mean_correlation_over(synth, truth, {true, true, false, false, false, false})));
  EXPECT_THROW(mean_correlation_over(synth, truth, {true}), std::invalid_argument);
}

TEST(Metrics, SummaryAveragesDefinedValuesOnly) {
  SentenceScore a, b;
  a.mse = 1;
  a.cc = 0.2;
  a.cc_by_param = Eigen::Vector2d(0.4, 0.0);
  a.cc_speech = 0.5;
  b.mse = 3;
  b.cc = 0.4;
  b.cc_by_param = Eigen::Vector2d(0.6, 0.2);
  b.cc_silence = 0.1;  // a has no silence figure, b none for speech
  MethodSummary m = summarise("x", {a, b});
  EXPECT_DOUBLE_EQ(m.amse, 2.0);
  EXPECT_DOUBLE_EQ(m.acc, 0.3);
  EXPECT_NEAR(m.amse_sd, std::sqrt(2.0), 1e-12);
  ASSERT_EQ(m.acc_by_param.size(), 2u);
  EXPECT_DOUBLE_EQ(m.acc_by_param[0], 0.5);
  EXPECT_DOUBLE_EQ(m.acc_by_param[1], 0.1);
  EXPECT_DOUBLE_EQ(m.acc_speech, 0.5);
  EXPECT_DOUBLE_EQ(m.acc_silence, 0.1);
}

// Worked by hand: differences (1, 0), (0, 1), (0, -3) give 11 / 6; per parameter, MSE 1/3
// over the truth's variance 8/3 and MSE 10/3 over variance 2, averaged: (1/8 + 5/3) / 2.
// A constant truth parameter counts in the MSE and is skipped by the normalised MSE.
TEST(Metrics, MseAndNormalisedMseWithWorkedAnswers) {
  Eigen::MatrixXd truth(3, 2), synth(3, 2);
  truth << 0, 1, 2, 1, 4, 4;
  synth << 1, 1, 2, 2, 4, 1;
  EXPECT_NEAR(mse(synth, truth), 11.0 / 6.0, 1e-15);
  EXPECT_NEAR(normalised_mse(synth, truth), (1.0 / 8.0 + 5.0 / 3.0) / 2.0, 1e-15);
  Eigen::MatrixXd truth3(3, 3), synth3(3, 3);
  truth3 << truth, Eigen::Vector3d::Constant(7);
  synth3 << synth, Eigen::Vector3d::Zero();
  EXPECT_NEAR(mse(synth3, truth3), (11.0 + 3 * 49.0) / 9.0, 1e-13);
  EXPECT_NEAR(normalised_mse(synth3, truth3), (1.0 / 8.0 + 5.0 / 3.0) / 2.0, 1e-15);
  EXPECT_NEAR(normalised_mse(truth, truth), 0.0, 0.0);
  EXPECT_THROW(mse(synth, synth3), std::invalid_argument);
}
