// Back-constraints (eq. 8 of the SSGPDM-VLMM paper; Lawrence and Quinonero-Candela 2006): the
// latent points as a kernel-based regression of the audio, x_i = sum_j A_j k(y_i, y_j), so
// that X = K A and training learns A instead of X. Synthesis then maps new audio to the
// latent space directly (map()) instead of starting from the nearest training frame.
//
// The kernel is an RBF over the audio standardised per column (constant columns dropped),
// exp(-gamma/2 |y - y'|^2), with gamma = 2 / the mean squared distance between training
// frames: fixed, not learnt, as in Lawrence's KBR constraints.
#pragma once
#include <Eigen/Core>

#include "gp/optimise.hpp"

namespace talkhead::gp {

class BackConstraint {
 public:
  BackConstraint() = default;  // none: enabled() is false
  // Y: the centred training audio (N x D), N >= 2.
  static BackConstraint over(const Eigen::MatrixXd& Y);
  // A stored constraint: the same audio, the kernel's inverse width and the weights A (N x d).
  static BackConstraint from_parts(const Eigen::MatrixXd& Y, double gamma, Eigen::MatrixXd weights);

  bool enabled() const { return gamma_ > 0; }
  double gamma() const { return gamma_; }
  const Eigen::MatrixXd& weights() const { return A_; }
  void set_weights(Eigen::MatrixXd A) { A_ = std::move(A); }

  // X = K A for weights A (rows as the training frames).
  Eigen::MatrixXd latent(const Eigen::MatrixXd& A) const { return K_ * A; }
  // Weights whose latent points are near X (ridge solve of K A = X): the optimiser's start.
  Eigen::MatrixXd weights_for(const Eigen::MatrixXd& X) const;
  // The latent point of a new centred audio frame: k(y, Y) A. Requires enabled().
  Eigen::VectorXd map(const Eigen::VectorXd& y_centred) const;

  // The objective over [A row-major; rest] of `f`, whose parameters are [X row-major; rest]:
  // the gradient with respect to A is K dF/dX (K is symmetric).
  Objective constrain(const Objective& f, int latent_dim) const;

 private:
  Eigen::RowVectorXd scale_;  // 1 / sd per audio column (0 for a constant one)
  Eigen::MatrixXd inputs_;    // the training audio, scaled
  double gamma_ = 0;
  Eigen::MatrixXd K_, A_;
};

}  // namespace talkhead::gp
