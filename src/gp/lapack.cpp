#include "gp/lapack.hpp"

#include <cmath>

extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotri_(const char* uplo, const int* n, double* a, const int* lda, int* info);
}

namespace talkhead::gp {

bool inverse_spd(const Eigen::MatrixXd& K, Eigen::MatrixXd& inverse, double* logdet, double* jitter) {
  const int n = static_cast<int>(K.rows());
  const char lower = 'L';
  const double scale = K.diagonal().mean();
  *jitter = 0.0;
  for (double rel = 0.0; rel <= 1e-2; rel = rel == 0.0 ? 1e-8 : rel * 10) {
    inverse = K;
    if (rel > 0) inverse.diagonal().array() += rel * scale;
    int info = 0;
    dpotrf_(&lower, &n, inverse.data(), &n, &info);
    if (info != 0) continue;
    *jitter = rel * scale;
    *logdet = 2.0 * inverse.diagonal().array().log().sum();
    dpotri_(&lower, &n, inverse.data(), &n, &info);
    if (info != 0) return false;
    inverse.triangularView<Eigen::StrictlyUpper>() = inverse.transpose();
    return true;
  }
  return false;
}

}  // namespace talkhead::gp
