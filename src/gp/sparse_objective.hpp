// The SGPDM objective with inducing points: each GP of eq. (4) (audio, visual, dynamics)
// replaced by the variational lower bound of Titsias (2009) on its marginal likelihood,
//   log p(T) >= log N(T | 0, Q_nn + s^2 I) - D / (2 s^2) tr(K_nn - Q_nn),
//   Q_nn = K_nm K_mm^-1 K_mn,
// over M inducing inputs U in the latent space, shared by the three GPs and learnt with X.
// Each term costs O(N M^2) instead of O(N^3): the whole corpus becomes one model.
//
// The parameter vector is [X row-major (N*d); U row-major (M*d); audio params; visual params]
// in SgpdmObjective's order. When U equals X the bound equals the exact objective (up to the
// jitter kept on K_mm), which the tests check. Linear dynamics kernels are not supported.
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <atomic>

#include "gp/objective.hpp"

namespace talkhead::gp {

// Relative jitter on K_mm: part of the model (the predictors use the same), so that the
// bound's gradients are exact.
constexpr double kInducingJitter = 1e-6;

// What one sparse GP term returns besides its value: gradients for its inputs, inducing points,
// targets and hyperparameters. It also holds the term's M x N and M x M intermediates, so that
// an optimiser's repeated calls reuse their memory (fresh pages cost more than the products on
// a virtual machine: measured 40% of the time in page faults before).
struct SparseGradient {
  Matrix dX, dU, dT;
  double d_log_alpha = 0, d_log_gamma = 0, d_log_beta = 0;
  Matrix D2mm, D2mn, Kmm, P, A, V, Ainv, C, S, AC, B, Gmm, Mmm, Gp;
  Eigen::LLT<Matrix> L;  // of K_mm
};

// The negated bound for targets T (N x D) at inputs X (N x d), RBF kernel alpha, gamma, noise
// precision beta, including the constant N D / 2 log 2 pi. Infinite if a factor fails.
double sparse_gp_term(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma, double beta,
                      SparseGradient& g, std::atomic<int>& jitter_events);

// What a sparse GP predictor needs: mean(x) = k(x, U)' mean_weights and
// variance(x) = alpha + s^2 - k' variance_matrix k, with variance_matrix = K_mm^-1 - A^-1,
// A = K_mm + beta K_mn K_nm, mean_weights = beta A^-1 K_mn T, both formed from the whitened
// factors (never A itself). False if a factor fails.
bool sparse_predictor_parts(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma,
                            double beta, Matrix& variance_matrix, Matrix& mean_weights);

class SparseSgpdmObjective {
 public:
  // Y, Z: centred data, rows aligned; layout.total() == rows; `inducing` points in d dimensions.
  SparseSgpdmObjective(const Matrix& Y, const Matrix& Z, SequenceLayout layout, int latent_dim, int inducing,
                       DynamicsParams dynamics);

  Eigen::Index size() const;
  Vector pack(const Matrix& X, const Matrix& U, const ObsParams& y, const ObsParams& z) const;
  void unpack(const Vector& p, Matrix& X, Matrix& U, ObsParams& y, ObsParams& z) const;
  double operator()(const Vector& p, Vector& grad) const;
  int jitter_events() const { return jitter_events_.load(); }

 private:
  const Matrix& Y_;
  const Matrix& Z_;
  SequenceLayout layout_;
  int d_, m_;
  DynamicsParams dyn_;
  mutable std::atomic<int> jitter_events_{0};
  // Reused across calls (not thread-safe: one optimiser per objective).
  mutable SparseGradient work_[3];
  mutable Matrix targets_[3], inputs_;
};

}  // namespace talkhead::gp
