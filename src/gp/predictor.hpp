// GP predictive distribution at a new input, with gradients: the building block of point
// and sequence inference (section 4.2.2) and of eq. (14).
//
// Kernel k(x, x') = alpha exp(-gamma/2 |x - x'|^2) + linear x.x', noise variance `noise`.
// Holds K^-1 and K^-1 T for the training inputs X and targets T (built once from a Cholesky
// factor); each query then costs O(N d + N^2) for the variance.
#pragma once
#include <Eigen/Core>

namespace talkhead::gp {

class GpPredictor {
 public:
  GpPredictor() = default;
  // Throws std::runtime_error if K cannot be factorised even with jitter.
  GpPredictor(const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, double alpha, double gamma, double noise,
              double linear = 0.0);
  // A sparse GP's predictor (sparse_objective.hpp): the same formulas with the inducing inputs
  // U in place of X, variance_matrix (K_mm^-1 - A^-1) in place of K^-1 and mean_weights in
  // place of K^-1 T. Requires U, variance_matrix and mean_weights of matching sizes.
  // Also a stored predictor (gp/persist.cpp): X, K^-1 and K^-1 T as they were built.
  static GpPredictor from_parts(Eigen::MatrixXd U, Eigen::MatrixXd variance_matrix, Eigen::MatrixXd mean_weights,
                                double alpha, double gamma, double noise, double linear = 0.0);

  // Predictive mean (targets' dimension) and variance (shared by all dimensions) at x.
  Eigen::VectorXd mean(const Eigen::VectorXd& x) const;
  double variance(const Eigen::VectorXd& x) const;

  // Negative log predictive density of `target` at x, without the constant:
  //   D/2 log s^2(x) + |target - mu(x)|^2 / (2 s^2(x)).
  // Adds its gradient with respect to x into *gx and to target into *gt (either may be null).
  double nll(const Eigen::VectorXd& x, const Eigen::VectorXd& target, Eigen::VectorXd* gx,
             Eigen::VectorXd* gt) const;

  const Eigen::MatrixXd& inputs() const { return X_; }
  const Eigen::MatrixXd& variance_matrix() const { return Kinv_; }
  const Eigen::MatrixXd& mean_weights() const { return KinvT_; }
  Eigen::Index size() const { return X_.rows(); }

 private:
  Eigen::VectorXd kvec(const Eigen::VectorXd& x) const;
  Eigen::MatrixXd X_;
  Eigen::MatrixXd Kinv_;
  Eigen::MatrixXd KinvT_;
  double alpha_ = 1, gamma_ = 1, noise_ = 1, linear_ = 0;
};

}  // namespace talkhead::gp
