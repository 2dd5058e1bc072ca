// The SGPDM training objective: the negative log of eq. (4),
//   -log P(Y|X) - log P(Z|X) - log P(X|dynamics),
// with eq. (5) for each observation space (RBF + white noise kernel, diagonal scaling W) and
// eq. (7) for the autoregressive dynamics over several sequences, plus an isotropic Gaussian
// prior on each sequence's first point.
//
// The parameter vector is [X row-major (N*d); for Y: log alpha, log gamma, log beta,
// log w (D_Y); the same for Z]. Dynamics hyperparameters are fixed (signal-to-noise ratio).
// Each term is computed from one Cholesky factor of its kernel matrix; the inverse is formed
// from the factor only because the gradient's trace term needs it.
#pragma once
#include <Eigen/Core>
#include <atomic>
#include <vector>

namespace talkhead::gp {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

struct ObsParams {
  double log_alpha = 0.0;  // RBF variance
  double log_gamma = 0.0;  // RBF inverse width
  double log_beta = 0.0;   // noise precision
  Vector log_w;            // per-dimension scaling W
};

struct DynamicsParams {
  bool enabled = true;
  double alpha = 1.0;          // RBF variance
  double gamma = 1.0;          // RBF inverse width
  double linear = 0.0;         // variance of an added linear kernel (0 = none)
  double noise = 0.01;         // noise variance = alpha / signal-to-noise ratio
  double first_point_var = 1.0;  // isotropic prior on each sequence's first point
};

// Which rows feed the dynamics: pairs (t-1, t) inside each sequence, never across.
struct SequenceLayout {
  std::vector<int> lengths;
  std::vector<int> in_rows, out_rows, first_rows;
  explicit SequenceLayout(std::vector<int> lengths);
  int total() const;
};

// One kernel term's N x N intermediates, kept between an optimiser's calls: fresh pages of
// that size cost more than the products on a virtual machine.
struct TermWorkspace {
  Matrix D2, Krbf, K, Kinv, T, KinvT;
};

class SgpdmObjective {
 public:
  // Y, Z: centred data, rows aligned; layout.total() == rows.
  SgpdmObjective(const Matrix& Y, const Matrix& Z, SequenceLayout layout, int latent_dim, DynamicsParams dynamics);

  Eigen::Index size() const;
  Vector pack(const Matrix& X, const ObsParams& y, const ObsParams& z) const;
  void unpack(const Vector& p, Matrix& X, ObsParams& y, ObsParams& z) const;
  // Negative log likelihood; writes its gradient into `grad`.
  double operator()(const Vector& p, Vector& grad) const;
  // How many factorisations needed added jitter so far (reported by training).
  int jitter_events() const { return jitter_events_.load(); }

  const SequenceLayout& layout() const { return layout_; }
  int latent_dim() const { return d_; }

 private:
  const Matrix& Y_;
  const Matrix& Z_;
  SequenceLayout layout_;
  int d_;
  DynamicsParams dyn_;
  mutable std::atomic<int> jitter_events_{0};
  mutable TermWorkspace work_[3];  // audio, visual, dynamics (not thread-safe: one optimiser each)
};

// The parts of the parameter vector both objectives share (exact and sparse): the audio and
// visual hyperparameters [log alpha, log gamma, log beta, log w] from index k on, k advanced.
void put_observation_params(const ObsParams& y, const ObsParams& z, Vector& p, Eigen::Index& k);
void get_observation_params(const Vector& p, Eigen::Index audio_dims, Eigen::Index visual_dims, ObsParams& y,
                            ObsParams& z, Eigen::Index& k);
// The isotropic prior on each sequence's first latent point: its value, gradient added to dX.
double first_point_prior(const Matrix& X, const SequenceLayout& layout, double variance, Matrix& dX);
Matrix gather_rows(const Matrix& X, const std::vector<int>& rows);

// RBF kernel alpha * exp(-gamma/2 * D2) of a symmetric squared-distance matrix: exp is the
// costliest elementwise step, so only the lower triangle is evaluated, in parallel, and mirrored.
Matrix rbf_from_distances(const Matrix& D2, double alpha, double gamma);

// Squared Euclidean distances between the rows of A and of B.
Matrix squared_distances(const Matrix& A, const Matrix& B);

}  // namespace talkhead::gp
