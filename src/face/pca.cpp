#include "face/pca.hpp"

#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace talkhead {

Pca Pca::fit(const Eigen::MatrixXd& samples, double fraction) {
  const Eigen::Index n = samples.rows(), d = samples.cols();
  if (n < 2 || d < 1) throw std::invalid_argument("Pca::fit needs at least two samples");
  if (!(fraction > 0 && fraction <= 1)) throw std::invalid_argument("Pca::fit: fraction must be in (0, 1]");
  Pca p;
  p.mean = samples.colwise().mean().transpose();
  const Eigen::MatrixXd X = samples.rowwise() - p.mean.transpose();
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;  // d x m, unit columns, decreasing variance
  if (n < d) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X * X.transpose());
    values = eig.eigenvalues().reverse();
    Eigen::MatrixXd u = eig.eigenvectors().rowwise().reverse();
    vectors = X.transpose() * u;
    for (Eigen::Index j = 0; j < vectors.cols(); ++j) {
      double norm = vectors.col(j).norm();
      vectors.col(j) = norm > 0 ? Eigen::VectorXd(vectors.col(j) / norm) : Eigen::VectorXd::Zero(d);
    }
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X.transpose() * X);
    values = eig.eigenvalues().reverse();
    vectors = eig.eigenvectors().rowwise().reverse();
  }
  values = values.cwiseMax(0.0) / static_cast<double>(n - 1);
  p.total_variance = values.sum();
  if (!(p.total_variance > 0)) throw std::invalid_argument("Pca::fit: samples do not vary");
  Eigen::Index k = 0;
  double acc = 0;
  while (k < values.size() && acc < fraction * p.total_variance * (1 - 1e-12)) acc += values[k++];
  p.variances = values.head(k);
  p.basis = vectors.leftCols(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    Eigen::Index at = 0;
    p.basis.col(j).cwiseAbs().maxCoeff(&at);
    if (p.basis(at, j) < 0) p.basis.col(j) *= -1;
  }
  return p;
}

}  // namespace talkhead
