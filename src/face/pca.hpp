// Principal component analysis keeping a fraction of the variance.
//
// Contract: fit() takes samples as rows (n >= 2); the basis has orthonormal columns ordered by
// decreasing variance, each column's largest-magnitude entry positive (a deterministic sign);
// it keeps the fewest components whose variance sums to at least `fraction` of the total
// (0 < fraction <= 1). Works in the n x n Gram space when samples are fewer than dimensions.
#pragma once
#include <Eigen/Core>

namespace talkhead {

struct Pca {
  Eigen::VectorXd mean;
  Eigen::MatrixXd basis;      // d x k
  Eigen::VectorXd variances;  // k, sample variances (n - 1 denominator)
  double total_variance = 0;  // of all components, kept or not

  static Pca fit(const Eigen::MatrixXd& samples, double fraction);
  Eigen::Index size() const { return basis.cols(); }
  Eigen::VectorXd project(const Eigen::VectorXd& x) const { return basis.transpose() * (x - mean); }
  Eigen::VectorXd reconstruct(const Eigen::VectorXd& b) const { return mean + basis * b; }
  double retained() const { return variances.sum() / total_variance; }
};

}  // namespace talkhead
