// Cholesky factorisation and inverse-from-factor through LAPACK (OpenBLAS: dpotrf, dpotri),
// which exploit the factor's triangularity; Eigen's generic solves do not.
#pragma once
#include <Eigen/Core>

namespace talkhead::gp {

// Factors K = L L^T and forms K^-1 from L. If the factorisation fails, jitter of 1e-8 .. 1e-2
// times the mean diagonal is added in escalating steps; *jitter receives what was added.
// Returns false if K is not positive definite even then.
bool inverse_spd(const Eigen::MatrixXd& K, Eigen::MatrixXd& inverse, double* logdet, double* jitter);

}  // namespace talkhead::gp
