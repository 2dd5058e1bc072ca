#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "methods/voice_puppetry.hpp"

using namespace talkhead;

namespace {

// Sequences from a known 2-state HMM in 2-D: means (0,0) and (5,5), unit variance, sticky
// transitions.
std::vector<Eigen::MatrixXd> sample_known_hmm(int sequences, int length, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::MatrixXd> out;
  for (int s = 0; s < sequences; ++s) {
    Eigen::MatrixXd x(length, 2);
    int state = s % 2;
    for (int t = 0; t < length; ++t) {
      if (u(rng) < 0.1) state = 1 - state;
      x(t, 0) = 5.0 * state + noise(rng);
      x(t, 1) = 5.0 * state + noise(rng);
    }
    out.push_back(x);
  }
  return out;
}

}  // namespace

TEST(GaussianHmm, BaumWelchNeverDecreasesTheLikelihoodAndRecoversTheMeans) {
  auto data = sample_known_hmm(10, 200, 5);
  GaussianHmm h = GaussianHmm::initialise(data, 2, 3);
  h.mean << 1, 2, 3, 1;  // a poor start, so the iterations have work to do
  auto ll = h.baum_welch(data, 15);
  ASSERT_EQ(ll.size(), 15u);
  for (std::size_t i = 1; i < ll.size(); ++i) EXPECT_GE(ll[i], ll[i - 1] - 1e-6 * std::abs(ll[i - 1])) << i;
  EXPECT_GT(ll.back(), ll.front());
  Eigen::Index lo = h.mean(0, 0) < h.mean(1, 0) ? 0 : 1;
  EXPECT_NEAR(h.mean(lo, 0), 0.0, 0.15);
  EXPECT_NEAR(h.mean(lo, 1), 0.0, 0.15);
  EXPECT_NEAR(h.mean(1 - lo, 0), 5.0, 0.15);
  EXPECT_NEAR(h.var(lo, 0), 1.0, 0.15);
  EXPECT_NEAR(std::exp(h.transition(lo, lo)), 0.9, 0.03);
  // Viterbi on a clean sequence follows the states.
  Eigen::MatrixXd clean(6, 2);
  clean << 0, 0, 0, 0, 5, 5, 5, 5, 5, 5, 0, 0;
  auto path = h.viterbi(h.emission(clean));
  EXPECT_EQ(path[0], lo);
  EXPECT_EQ(path[3], 1 - lo);
  EXPECT_EQ(path[5], lo);
}

TEST(VoicePuppetry, TrajectoryIsTheExactMinimiser) {
  // Hand case: 3 frames, one dimension, means 0, 3, 0 with variance 1, velocity means 0 with
  // variance 1. Objective z0^2 + (z1-3)^2 + z2^2 + (z1-z0)^2 + (z2-z1)^2: its normal
  // equations [2 -1 0; -1 3 -1; 0 -1 2] z = [0 3 0] give z = (0.75, 1.5, 0.75).
  Eigen::MatrixXd m(3, 1), v = Eigen::MatrixXd::Ones(3, 1), dm = Eigen::MatrixXd::Zero(3, 1), dv = v;
  m << 0, 3, 0;
  Eigen::MatrixXd z = most_likely_trajectory(m, v, dm, dv);
  EXPECT_NEAR(z(0, 0), 0.75, 1e-12);
  EXPECT_NEAR(z(1, 0), 1.5, 1e-12);
  EXPECT_NEAR(z(2, 0), 0.75, 1e-12);
  // A random case against the dense normal equations.
  std::srand(4);
  const int T = 12;
  Eigen::MatrixXd M = Eigen::MatrixXd::Random(T, 1), V = Eigen::MatrixXd::Random(T, 1).array().abs() + 0.1;
  Eigen::MatrixXd DM = Eigen::MatrixXd::Random(T, 1), DV = Eigen::MatrixXd::Random(T, 1).array().abs() + 0.1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(T, T);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(T);
  for (int t = 0; t < T; ++t) {
    A(t, t) += 1 / V(t);
    b(t) += M(t) / V(t);
  }
  for (int t = 1; t < T; ++t) {  // (z_t - z_{t-1} - dm_t)^2 / dv_t
    A(t, t) += 1 / DV(t);
    A(t - 1, t - 1) += 1 / DV(t);
    A(t, t - 1) -= 1 / DV(t);
    A(t - 1, t) -= 1 / DV(t);
    b(t) += DM(t) / DV(t);
    b(t - 1) -= DM(t) / DV(t);
  }
  Eigen::VectorXd expect = A.ldlt().solve(b);
  EXPECT_NEAR((most_likely_trajectory(M, V, DM, DV).col(0) - expect).norm(), 0, 1e-10);
}
