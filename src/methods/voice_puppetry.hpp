// Brand's Voice Puppetry (SIGGRAPH 1999) as a baseline: an HMM with diagonal Gaussian outputs
// learnt by Baum-Welch on visual features and their velocities; each state's audio density
// estimated from the training audio weighted by the state occupancies (the remapping); at
// synthesis the Viterbi state sequence of the test audio under the remapped HMM, and the
// visual trajectory most likely under those states' position and velocity densities, from one
// linear (tridiagonal, per dimension) system. No entropic prior.
//
// Contract: the HMM is trained from a seeded k-means start, so results are deterministic;
// baum_welch() returns the log-likelihood before each iteration (non-decreasing).
#pragma once
#include <cstdint>
#include <vector>

#include "methods/method.hpp"

namespace talkhead {

struct GaussianHmm {
  Eigen::VectorXd initial;     // S, log
  Eigen::MatrixXd transition;  // S x S, log
  Eigen::MatrixXd mean, var;   // S x D

  // Log-likelihood of each frame under each state: T x S.
  Eigen::MatrixXd emission(const Eigen::MatrixXd& x) const;
  // Log-likelihoods before each of `iterations` updates of the parameters on `sequences`;
  // `occupancy` receives the final state posteriors per sequence (T x S each).
  std::vector<double> baum_welch(const std::vector<Eigen::MatrixXd>& sequences, int iterations,
                                 std::vector<Eigen::MatrixXd>* occupancy = nullptr);
  std::vector<int> viterbi(const Eigen::MatrixXd& log_emission) const;
  // k-means start: S centres drawn from the frames (seeded), uniform transitions.
  static GaussianHmm initialise(const std::vector<Eigen::MatrixXd>& sequences, int states, std::uint64_t seed);
};

// argmin_z sum_t |z_t - m_t|^2 / v_t + sum_{t>0} |(z_t - z_{t-1}) - dm_t|^2 / dv_t, per column:
// the smooth trajectory through state means (one tridiagonal solve per dimension).
Eigen::MatrixXd most_likely_trajectory(const Eigen::MatrixXd& mean, const Eigen::MatrixXd& var,
                                       const Eigen::MatrixXd& velocity_mean, const Eigen::MatrixXd& velocity_var);

MethodPtr train_voice_puppetry(const MethodTrainingData& train, const MethodTrainingData& validation);
MethodPtr read_voice_puppetry(BinaryReader& r);

}  // namespace talkhead
