#include "gp/sparse_objective.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "gp/lapack.hpp"

namespace talkhead::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;


// Squared distances between the rows of A and B into D (no new allocation once sized).
void distances_into(const Matrix& A, const Matrix& B, Matrix& D) {
  D.resize(A.rows(), B.rows());
  D.noalias() = -2.0 * A * B.transpose();
  D.colwise() += A.rowwise().squaredNorm();
  D.rowwise() += B.rowwise().squaredNorm().transpose();
  D = D.cwiseMax(0.0);
}

// The kernel blocks every sparse term starts from, in the whitened form that stays accurate
// when K_mm is ill-conditioned (many inducing points close together): K_mm = L L',
// V = L^-1 K_mn, Ã = I + beta V V' (eigenvalues >= 1), Ã^-1, and E = Ã^-1 V T. A = L Ã L', so
// nothing of the size of beta K_mn K_nm is ever inverted or subtracted.
bool factor_blocks(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma, double beta,
                   SparseGradient& w, double& logdet_a_tilde, std::atomic<int>* jitter_events) {
  const Eigen::Index M = U.rows();
  distances_into(U, U, w.D2mm);
  distances_into(U, X, w.D2mn);
  w.Kmm = alpha * (-0.5 * gamma * w.D2mm).array().exp();
  w.Kmm.diagonal().array() += kInducingJitter * alpha;
  w.P = alpha * (-0.5 * gamma * w.D2mn).array().exp();
  // A line search may try hyperparameters whose kernel under- or overflows: no bound there.
  if (!(alpha > 0) || !std::isfinite(alpha) || !(gamma >= 0) || !std::isfinite(gamma) || !(beta > 0) ||
      !std::isfinite(beta))
    return false;
  // Cholesky of K_mm, with more jitter (1e-6 .. 1e-2 of alpha) only if the model's own does not
  // suffice (counted); a fixed number of attempts.
  bool factored = false;
  for (int attempt = 0; attempt < 6 && !factored; ++attempt) {
    w.A = w.Kmm;
    if (attempt > 0) w.A.diagonal().array() += 1e-6 * std::pow(10.0, attempt - 1) * alpha;
    w.L.compute(w.A);
    factored = w.L.info() == Eigen::Success;
    if (factored && attempt > 0 && jitter_events) ++*jitter_events;
  }
  if (!factored) return false;
  w.V = w.P;
  w.L.matrixL().solveInPlace(w.V);
  w.S.resize(M, M);
  w.S.noalias() = w.V * w.V.transpose();  // V V' = L^-1 K_mn K_nm L^-T
  w.A = beta * w.S;
  w.A.diagonal().array() += 1.0;
  Eigen::LLT<Matrix> la(w.A);
  if (la.info() != Eigen::Success) return false;
  logdet_a_tilde = 2.0 * la.matrixLLT().diagonal().array().log().sum();
  w.Ainv = la.solve(Matrix::Identity(M, M));
  w.C.resize(M, T.cols());
  w.C.noalias() = w.V * T;  // C~ = V T
  w.AC = la.solve(w.C);     // E = Ã^-1 C~
  return true;
}

}  // namespace

double sparse_gp_term(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma, double beta,
                      SparseGradient& g, std::atomic<int>& jitter_events) {
  const double N = static_cast<double>(X.rows()), D = static_cast<double>(T.cols());
  const Eigen::Index M = U.rows();
  double logdet_a_tilde = 0;
  if (!factor_blocks(X, U, T, alpha, gamma, beta, g, logdet_a_tilde, &jitter_events))
    return std::numeric_limits<double>::infinity();
  const Matrix& E = g.AC;
  const double tt = T.squaredNorm(), cac = g.C.cwiseProduct(E).sum(), tr_kinv_s = g.S.trace();
  // log|A| - log|K_mm| = log|Ã|; C'A^-1 C = C~'Ã^-1 C~; tr(K_mm^-1 K_mn K_nm) = tr(V V').
  double value = 0.5 * D * (logdet_a_tilde - N * std::log(beta)) + 0.5 * beta * tt - 0.5 * beta * beta * cac +
                 0.5 * D * beta * (N * alpha - tr_kinv_s) + 0.5 * N * D * kLog2Pi;

  // dF/dK_mm = L^-T W_mm L^-1 and dF/dK_mn = L^-T W_p, with (in the whitened space)
  //   W_mm = D/2 (Ã^-1 - I) + beta^2/2 E E' + D beta/2 V V',
  //   W_p  = (D beta (Ã^-1 - I) + beta^3 E E') V - beta^2 E T'.
  g.B.resize(M, M);
  g.B.noalias() = E * E.transpose();
  Matrix& AinvI = g.Ainv;
  AinvI.diagonal().array() -= 1.0;  // Ã^-1 - I
  // L^-T W_p = (L^-T M L^-1) K_mn - beta^2 (L^-T E) T' for M = D beta (Ã^-1 - I) + beta^3 E E':
  // the M x M whitening costs O(M^3), not another O(N M^2) solve.
  g.Mmm = D * beta * AinvI + beta * beta * beta * g.B;
  g.L.matrixU().solveInPlace(g.Mmm);
  g.Mmm.transposeInPlace();
  g.L.matrixU().solveInPlace(g.Mmm);
  Matrix LE = E;
  g.L.matrixU().solveInPlace(LE);
  g.Gp.resize(M, X.rows());
  g.Gp.noalias() = g.Mmm * g.P;
  g.Gp.noalias() -= beta * beta * LE * T.transpose();
  g.Gmm = 0.5 * D * AinvI + 0.5 * beta * beta * g.B + 0.5 * D * beta * g.S;
  g.L.matrixU().solveInPlace(g.Gmm);                                // L^-T W_mm
  g.Gmm.transposeInPlace();                                          // W_mm' L^-1 = (L^-T W_mm)'
  g.L.matrixU().solveInPlace(g.Gmm);                                 // L^-T W_mm L^-1 (symmetric)
  g.dT = beta * T;
  g.dT.noalias() -= beta * beta * g.V.transpose() * E;  // P' A^-1 C = V' E

  // d/d beta, from the whitened pieces: tr(A^-1 S) = tr(Ã^-1 V V'), tr(B S) = |V' E|^2.
  const double tr_ainv_s = (AinvI.cwiseProduct(g.S)).sum() + tr_kinv_s;
  const double bs = (g.V.transpose() * E).squaredNorm();
  const double d_beta = 0.5 * D * tr_ainv_s - 0.5 * D * N / beta + 0.5 * tt - beta * cac + 0.5 * beta * beta * bs +
                        0.5 * D * N * alpha - 0.5 * D * tr_kinv_s;
  g.d_log_beta = beta * d_beta;

  const double jitter_part = kInducingJitter * alpha * g.Gmm.trace();  // K_mm's jitter scales with alpha
  g.Kmm.diagonal().array() -= kInducingJitter * alpha;  // K_mm's RBF part: what U moves
  g.Gmm.array() *= g.Kmm.array();                        // now G_mm o K_mm
  g.Gp.array() *= g.P.array();                           // now G_P o P
  const auto& Hm = g.Gmm;
  const auto& Hp = g.Gp;
  g.d_log_alpha = Hm.sum() + jitter_part + Hp.sum() + 0.5 * D * beta * N * alpha;
  g.d_log_gamma = -0.5 * gamma * (Hm.cwiseProduct(g.D2mm).sum() + Hp.cwiseProduct(g.D2mn).sum());
  g.dX.resize(X.rows(), X.cols());
  g.dX.noalias() = Hp.transpose() * U;
  g.dX -= Hp.colwise().sum().transpose().asDiagonal() * X;
  g.dX *= gamma;
  g.dU.resize(M, U.cols());
  g.dU.noalias() = Hp * X + 2.0 * Hm * U;
  g.dU -= (Hp.rowwise().sum() + 2.0 * Hm.rowwise().sum()).asDiagonal() * U;
  g.dU *= gamma;
  return value;
}

bool sparse_predictor_parts(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma,
                            double beta, Matrix& variance_matrix, Matrix& mean_weights) {
  SparseGradient w;
  double logdet = 0;
  if (!factor_blocks(X, U, T, alpha, gamma, beta, w, logdet, nullptr)) return false;
  // K_mm^-1 - A^-1 = L^-T (I - Ã^-1) L^-1; beta A^-1 K_mn T = beta L^-T E.
  variance_matrix = -w.Ainv;
  variance_matrix.diagonal().array() += 1.0;
  w.L.matrixU().solveInPlace(variance_matrix);
  variance_matrix.transposeInPlace();
  w.L.matrixU().solveInPlace(variance_matrix);
  mean_weights = beta * w.AC;
  w.L.matrixU().solveInPlace(mean_weights);
  return true;
}

SparseSgpdmObjective::SparseSgpdmObjective(const Matrix& Y, const Matrix& Z, SequenceLayout layout, int latent_dim,
                                           int inducing, DynamicsParams dynamics)
    : Y_(Y), Z_(Z), layout_(std::move(layout)), d_(latent_dim), m_(inducing), dyn_(dynamics) {}

Eigen::Index SparseSgpdmObjective::size() const { return (Y_.rows() + m_) * d_ + 6 + Y_.cols() + Z_.cols(); }

Vector SparseSgpdmObjective::pack(const Matrix& X, const Matrix& U, const ObsParams& y, const ObsParams& z) const {
  Vector p(size());
  Eigen::Index k = 0;
  for (const Matrix* A : {&X, &U})
    for (Eigen::Index i = 0; i < A->rows(); ++i)
      for (Eigen::Index j = 0; j < d_; ++j) p[k++] = (*A)(i, j);
  put_observation_params(y, z, p, k);
  return p;
}

void SparseSgpdmObjective::unpack(const Vector& p, Matrix& X, Matrix& U, ObsParams& y, ObsParams& z) const {
  X.resize(Y_.rows(), d_);
  U.resize(m_, d_);
  Eigen::Index k = 0;
  for (Matrix* A : {&X, &U})
    for (Eigen::Index i = 0; i < A->rows(); ++i)
      for (Eigen::Index j = 0; j < d_; ++j) (*A)(i, j) = p[k++];
  get_observation_params(p, Y_.cols(), Z_.cols(), y, z, k);
}

double SparseSgpdmObjective::operator()(const Vector& p, Vector& grad) const {
  Matrix X, U;
  ObsParams py, pz;
  unpack(p, X, U, py, pz);
  grad.setZero(size());
  const bool dynamics = dyn_.enabled && !layout_.in_rows.empty();
  // The three GP terms are independent: one per thread, each with serial BLAS, so that the
  // result does not depend on the number of threads (a threaded BLAS rounds differently).
  SerialBlas serial;
  double value[3] = {0, 0, 0};
  const ObsParams* obs[2] = {&py, &pz};
  const Matrix* data[2] = {&Y_, &Z_};
  std::exception_ptr errors[3];  // nothing may leave the parallel region
#pragma omp parallel for schedule(dynamic, 1) num_threads(2)
  for (int term = 0; term < 3; ++term) {
    try {
      if (term < 2) {
        targets_[term] = *data[term] * obs[term]->log_w.array().exp().matrix().asDiagonal();
        value[term] = sparse_gp_term(X, U, targets_[term], std::exp(obs[term]->log_alpha),
                                     std::exp(obs[term]->log_gamma), std::exp(obs[term]->log_beta), work_[term],
                                     jitter_events_);
      } else if (dynamics) {
        inputs_ = gather_rows(X, layout_.in_rows);
        targets_[2] = gather_rows(X, layout_.out_rows);
        value[2] = sparse_gp_term(inputs_, U, targets_[2], dyn_.alpha, dyn_.gamma, 1.0 / dyn_.noise, work_[2],
                                  jitter_events_);
      }
    } catch (...) {
      errors[term] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  double f = value[0] + value[1] + value[2];
  if (!std::isfinite(f)) return std::numeric_limits<double>::infinity();
  Matrix dX = Matrix::Zero(X.rows(), d_), dU = Matrix::Zero(m_, d_);
  Vector dw[2];
  for (int term = 0; term < 2; ++term) {
    const SparseGradient& g = work_[term];
    f -= static_cast<double>(X.rows()) * obs[term]->log_w.sum();
    dX += g.dX;
    dU += g.dU;
    dw[term] = targets_[term].cwiseProduct(g.dT).colwise().sum().transpose().array() - static_cast<double>(X.rows());
  }
  f += first_point_prior(X, layout_, dyn_.first_point_var, dX);
  if (dynamics) {
    const SparseGradient& g = work_[2];
    for (std::size_t i = 0; i < layout_.in_rows.size(); ++i) {
      dX.row(layout_.in_rows[i]) += g.dX.row(static_cast<Eigen::Index>(i));
      dX.row(layout_.out_rows[i]) += g.dT.row(static_cast<Eigen::Index>(i));
    }
    dU += g.dU;
  }
  Eigen::Index k = 0;
  for (const Matrix* A : {&dX, &dU})
    for (Eigen::Index i = 0; i < A->rows(); ++i)
      for (Eigen::Index j = 0; j < d_; ++j) grad[k++] = (*A)(i, j);
  for (int o = 0; o < 2; ++o) {
    grad[k++] = work_[o].d_log_alpha;
    grad[k++] = work_[o].d_log_gamma;
    grad[k++] = work_[o].d_log_beta;
    grad.segment(k, dw[o].size()) = dw[o];
    k += dw[o].size();
  }
  return f;
}

}  // namespace talkhead::gp
