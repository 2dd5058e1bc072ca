// Synthetic data with known structure for the GP tests.
#pragma once
#include <cmath>
#include <random>
#include <vector>

#include "gp/sgpdm.hpp"

namespace talkhead::gp::synthetic {

inline Matrix random_matrix(std::mt19937& rng, int r, int c, double scale = 1.0) {
  std::normal_distribution<double> n(0.0, scale);
  Matrix m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = n(rng);
  return m;
}

// A smooth 2-D latent trajectory mapped by fixed random nonlinear functions to 20 and 30
// dimensions; several sequences. The model must predict held-out visual vectors from audio.
struct Synthetic {
  Matrix Y, Z;
  std::vector<int> lengths;
};

inline Synthetic make_synthetic(int sequences, int length, unsigned seed, const Matrix& Ay, const Matrix& Az) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0, 2 * M_PI), rate(0.12, 0.2);
  std::normal_distribution<double> noise(0.0, 0.02);
  Synthetic s;
  s.Y.resize(sequences * length, 20);
  s.Z.resize(sequences * length, 30);
  for (int q = 0; q < sequences; ++q) {
    double ph = phase(rng), w = rate(rng);
    for (int t = 0; t < length; ++t) {
      Eigen::Vector3d h(std::cos(ph + w * t), std::sin(2 * (ph + w * t)) * 0.6, 1.0);
      int row = q * length + t;
      for (int j = 0; j < 20; ++j) s.Y(row, j) = std::tanh(Ay.row(j).dot(h)) + noise(rng);
      for (int j = 0; j < 30; ++j) s.Z(row, j) = std::sin(Az.row(j).dot(h)) + noise(rng);
    }
    s.lengths.push_back(length);
  }
  return s;
}

inline double mean_correlation(const Matrix& A, const Matrix& B) {
  double sum = 0;
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    Vector a = A.col(j).array() - A.col(j).mean(), b = B.col(j).array() - B.col(j).mean();
    double den = a.norm() * b.norm();
    sum += den > 0 ? a.dot(b) / den : 0.0;
  }
  return sum / A.cols();
}

}  // namespace talkhead::gp::synthetic
