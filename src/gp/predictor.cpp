#include "gp/predictor.hpp"

#include <cmath>
#include <stdexcept>

#include "gp/lapack.hpp"
#include "gp/objective.hpp"

namespace talkhead::gp {

GpPredictor::GpPredictor(const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, double alpha, double gamma,
                         double noise, double linear)
    : X_(X), alpha_(alpha), gamma_(gamma), noise_(noise), linear_(linear) {
  Matrix K = rbf_from_distances(squared_distances(X, X), alpha, gamma);
  if (linear > 0) K.noalias() += linear * X * X.transpose();
  K.diagonal().array() += noise;
  double jitter = 0, logdet = 0;
  if (!inverse_spd(K, Kinv_, &logdet, &jitter)) throw std::runtime_error("GP kernel matrix is not positive definite");
  KinvT_.noalias() = Kinv_ * T;
}

GpPredictor GpPredictor::from_parts(Eigen::MatrixXd U, Eigen::MatrixXd variance_matrix, Eigen::MatrixXd mean_weights,
                                    double alpha, double gamma, double noise, double linear) {
  GpPredictor p;
  p.X_ = std::move(U);
  p.Kinv_ = std::move(variance_matrix);
  p.KinvT_ = std::move(mean_weights);
  p.alpha_ = alpha;
  p.gamma_ = gamma;
  p.noise_ = noise;
  p.linear_ = linear;
  return p;
}

Eigen::VectorXd GpPredictor::kvec(const Eigen::VectorXd& x) const {
  Eigen::VectorXd d2 = (X_.rowwise() - x.transpose()).rowwise().squaredNorm();
  Eigen::VectorXd k = (alpha_ * (-0.5 * gamma_ * d2).array().exp()).matrix();
  if (linear_ > 0) k.noalias() += linear_ * X_ * x;
  return k;
}

Eigen::VectorXd GpPredictor::mean(const Eigen::VectorXd& x) const { return KinvT_.transpose() * kvec(x); }

double GpPredictor::variance(const Eigen::VectorXd& x) const {
  Eigen::VectorXd k = kvec(x);
  double prior = alpha_ + noise_ + linear_ * x.squaredNorm();
  return std::max(prior - k.dot(Kinv_ * k), 1e-12);
}

double GpPredictor::nll(const Eigen::VectorXd& x, const Eigen::VectorXd& target, Eigen::VectorXd* gx,
                        Eigen::VectorXd* gt) const {
  const double D = static_cast<double>(target.size());
  Eigen::VectorXd d2 = (X_.rowwise() - x.transpose()).rowwise().squaredNorm();
  Eigen::VectorXd krbf = (alpha_ * (-0.5 * gamma_ * d2).array().exp()).matrix();
  Eigen::VectorXd k = krbf;
  if (linear_ > 0) k.noalias() += linear_ * X_ * x;
  Eigen::VectorXd Kinvk = Kinv_ * k;
  double s2 = std::max(alpha_ + noise_ + linear_ * x.squaredNorm() - k.dot(Kinvk), 1e-12);
  Eigen::VectorXd r = target - KinvT_.transpose() * k;
  double value = 0.5 * D * std::log(s2) + 0.5 * r.squaredNorm() / s2;
  if (gt) *gt += r / s2;
  if (gx) {
    // J = dk/dx (N x d): -gamma krbf_j (x - x_j) + linear x_j
    Eigen::MatrixXd diff = (-X_).rowwise() + x.transpose();  // row j: x - x_j
    Eigen::MatrixXd J = (-gamma_ * krbf).asDiagonal() * diff;
    if (linear_ > 0) J += linear_ * X_;
    Eigen::VectorXd ds2 = -2.0 * J.transpose() * Kinvk;
    if (linear_ > 0) ds2 += 2.0 * linear_ * x;
    double q = 0.5 * D / s2 - 0.5 * r.squaredNorm() / (s2 * s2);
    *gx += -(J.transpose() * (KinvT_ * r)) / s2 + q * ds2;
  }
  return value;
}

}  // namespace talkhead::gp
