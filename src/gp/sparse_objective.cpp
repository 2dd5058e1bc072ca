#include "gp/sparse_objective.hpp"

#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "gp/lapack.hpp"

namespace talkhead::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;

Matrix gather_rows(const Matrix& X, const std::vector<int>& rows) {
  Matrix out(rows.size(), X.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(i) = X.row(rows[i]);
  return out;
}

// Squared distances between the rows of A and B into D (no new allocation once sized).
void distances_into(const Matrix& A, const Matrix& B, Matrix& D) {
  D.resize(A.rows(), B.rows());
  D.noalias() = -2.0 * A * B.transpose();
  D.colwise() += A.rowwise().squaredNorm();
  D.rowwise() += B.rowwise().squaredNorm().transpose();
  D = D.cwiseMax(0.0);
}

// The kernel blocks every sparse term starts from, into w: K_mm (with its jitter), P = K_mn,
// K_mm^-1, A^-1 for A = K_mm + beta P P', C = P T, and their log-determinants.
bool factor_blocks(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma, double beta,
                   SparseGradient& w, double& logdet_kmm, double& logdet_a, std::atomic<int>* jitter_events) {
  distances_into(U, U, w.D2mm);
  distances_into(U, X, w.D2mn);
  w.Kmm = alpha * (-0.5 * gamma * w.D2mm).array().exp();
  w.Kmm.diagonal().array() += kInducingJitter * alpha;
  w.P = alpha * (-0.5 * gamma * w.D2mn).array().exp();
  w.S.resize(U.rows(), U.rows());
  w.S.noalias() = w.P * w.P.transpose();
  w.A = w.Kmm + beta * w.S;
  double jitter = 0;
  if (!inverse_spd(w.Kmm, w.Kinv, &logdet_kmm, &jitter)) return false;
  if (jitter > 0 && jitter_events) ++*jitter_events;
  if (!inverse_spd(w.A, w.Ainv, &logdet_a, &jitter)) return false;
  if (jitter > 0 && jitter_events) ++*jitter_events;
  w.C.resize(U.rows(), T.cols());
  w.C.noalias() = w.P * T;
  return true;
}

}  // namespace

double sparse_gp_term(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma, double beta,
                      SparseGradient& g, std::atomic<int>& jitter_events) {
  const double N = static_cast<double>(X.rows()), D = static_cast<double>(T.cols());
  const Eigen::Index M = U.rows();
  double logdet_kmm = 0, logdet_a = 0;
  if (!factor_blocks(X, U, T, alpha, gamma, beta, g, logdet_kmm, logdet_a, &jitter_events))
    return std::numeric_limits<double>::infinity();
  g.AC.resize(M, T.cols());
  g.AC.noalias() = g.Ainv * g.C;
  g.B.resize(M, M);
  g.B.noalias() = g.AC * g.AC.transpose();
  g.KinvS.resize(M, M);
  g.KinvS.noalias() = g.Kinv * g.S;
  const double tt = T.squaredNorm(), cac = g.C.cwiseProduct(g.AC).sum(), tr_kinv_s = g.KinvS.trace();
  double value = 0.5 * D * (logdet_a - logdet_kmm - N * std::log(beta)) + 0.5 * beta * tt - 0.5 * beta * beta * cac +
                 0.5 * D * beta * (N * alpha - tr_kinv_s) + 0.5 * N * D * kLog2Pi;

  // dF/dK_mm and dF/dK_mn (both through A, C and the trace term), then chained to each parameter.
  g.Gmm = 0.5 * D * (g.Ainv - g.Kinv) + 0.5 * beta * beta * g.B;
  g.Gmm.noalias() += 0.5 * D * beta * g.KinvS * g.Kinv;
  g.Mmm = D * beta * (g.Ainv - g.Kinv) + beta * beta * beta * g.B;
  g.Gp.resize(M, X.rows());
  g.Gp.noalias() = g.Mmm * g.P;
  g.Gp.noalias() -= beta * beta * g.AC * T.transpose();
  g.dT = beta * T;
  g.dT.noalias() -= beta * beta * g.P.transpose() * g.AC;

  const double jitter_part = kInducingJitter * alpha * g.Gmm.trace();  // K_mm's jitter scales with alpha
  g.Kmm.diagonal().array() -= kInducingJitter * alpha;  // K_mm's RBF part: what U moves
  g.Gmm.array() *= g.Kmm.array();                        // now G_mm o K_mm
  g.Gp.array() *= g.P.array();                           // now G_P o P
  const auto& Hm = g.Gmm;
  const auto& Hp = g.Gp;
  g.d_log_alpha = Hm.sum() + jitter_part + Hp.sum() + 0.5 * D * beta * N * alpha;
  g.d_log_gamma = -0.5 * gamma * (Hm.cwiseProduct(g.D2mm).sum() + Hp.cwiseProduct(g.D2mn).sum());
  const double d_beta = 0.5 * D * g.Ainv.cwiseProduct(g.S).sum() - 0.5 * D * N / beta + 0.5 * tt - beta * cac +
                        0.5 * beta * beta * g.B.cwiseProduct(g.S).sum() + 0.5 * D * N * alpha - 0.5 * D * tr_kinv_s;
  g.d_log_beta = beta * d_beta;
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
  double logdet_kmm = 0, logdet_a = 0;
  if (!factor_blocks(X, U, T, alpha, gamma, beta, w, logdet_kmm, logdet_a, nullptr)) return false;
  variance_matrix = w.Kinv - w.Ainv;
  mean_weights.noalias() = beta * w.Ainv * w.C;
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
  for (const ObsParams* o : {&y, &z}) {
    p[k++] = o->log_alpha;
    p[k++] = o->log_gamma;
    p[k++] = o->log_beta;
    p.segment(k, o->log_w.size()) = o->log_w;
    k += o->log_w.size();
  }
  return p;
}

void SparseSgpdmObjective::unpack(const Vector& p, Matrix& X, Matrix& U, ObsParams& y, ObsParams& z) const {
  X.resize(Y_.rows(), d_);
  U.resize(m_, d_);
  Eigen::Index k = 0;
  for (Matrix* A : {&X, &U})
    for (Eigen::Index i = 0; i < A->rows(); ++i)
      for (Eigen::Index j = 0; j < d_; ++j) (*A)(i, j) = p[k++];
  for (auto [o, D] : {std::pair{&y, Y_.cols()}, std::pair{&z, Z_.cols()}}) {
    o->log_alpha = p[k++];
    o->log_gamma = p[k++];
    o->log_beta = p[k++];
    o->log_w = p.segment(k, D);
    k += D;
  }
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
#pragma omp parallel for schedule(dynamic, 1) num_threads(2)
  for (int term = 0; term < 3; ++term) {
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
  }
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
  for (int r : layout_.first_rows) {
    f += 0.5 * X.row(r).squaredNorm() / dyn_.first_point_var + 0.5 * d_ * (kLog2Pi + std::log(dyn_.first_point_var));
    dX.row(r) += X.row(r) / dyn_.first_point_var;
  }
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
