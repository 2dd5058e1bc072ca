#include "gp/back_constraint.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "gp/objective.hpp"

namespace talkhead::gp {
namespace {
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::RowVectorXd column_scale(const Eigen::MatrixXd& Y) {
  Eigen::RowVectorXd sd = (Y.colwise().squaredNorm() / static_cast<double>(Y.rows())).cwiseSqrt();
  return sd.unaryExpr([](double s) { return s > 1e-8 ? 1.0 / s : 0.0; });
}

Eigen::MatrixXd rbf(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double gamma) {
  return (-0.5 * gamma * squared_distances(A, B).array()).exp().matrix();
}
}  // namespace

BackConstraint BackConstraint::over(const Eigen::MatrixXd& Y) {
  BackConstraint b;
  b.scale_ = column_scale(Y);
  b.inputs_ = Y * b.scale_.asDiagonal();
  const Eigen::MatrixXd D2 = squared_distances(b.inputs_, b.inputs_);
  const double n = static_cast<double>(Y.rows());
  const double mean = D2.sum() / std::max(1.0, n * (n - 1));  // the diagonal is zero
  b.gamma_ = mean > 0 ? 2.0 / mean : 1.0;
  b.K_ = (-0.5 * b.gamma_ * D2.array()).exp().matrix();
  return b;
}

BackConstraint BackConstraint::from_parts(const Eigen::MatrixXd& Y, double gamma, Eigen::MatrixXd weights) {
  BackConstraint b;
  b.scale_ = column_scale(Y);
  b.inputs_ = Y * b.scale_.asDiagonal();
  b.gamma_ = gamma;
  b.K_ = rbf(b.inputs_, b.inputs_, gamma);
  b.A_ = std::move(weights);
  return b;
}

Eigen::MatrixXd BackConstraint::weights_for(const Eigen::MatrixXd& X) const {
  // A small ridge: K of near-duplicate frames is singular, and a start need not be exact.
  Eigen::MatrixXd R = K_;
  R.diagonal().array() += 1e-3;
  return R.ldlt().solve(X);
}

Eigen::VectorXd BackConstraint::map(const Eigen::VectorXd& y_centred) const {
  const Eigen::RowVectorXd y = y_centred.transpose().cwiseProduct(scale_);
  const Eigen::RowVectorXd k = (-0.5 * gamma_ * (inputs_.rowwise() - y).rowwise().squaredNorm().array()).exp().transpose();
  return (k * A_).transpose();
}

Objective BackConstraint::constrain(const Objective& f, int latent_dim) const {
  const Eigen::Index N = K_.rows();
  return [this, &f, N, latent_dim](const Vector& q, Vector& grad) {
    const Eigen::Map<const RowMajor> A(q.data(), N, latent_dim);
    Vector p = q;
    Eigen::Map<RowMajor>(p.data(), N, latent_dim) = K_ * A;
    Vector g;
    const double v = f(p, g);
    grad = g;
    Eigen::Map<RowMajor>(grad.data(), N, latent_dim) = K_ * Eigen::Map<const RowMajor>(g.data(), N, latent_dim);
    return v;
  };
}

}  // namespace talkhead::gp
