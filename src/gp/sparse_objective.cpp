#include "gp/sparse_objective.hpp"

#include <cmath>
#include <limits>

#include "gp/lapack.hpp"

namespace talkhead::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;

Matrix gather_rows(const Matrix& X, const std::vector<int>& rows) {
  Matrix out(rows.size(), X.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(i) = X.row(rows[i]);
  return out;
}

Matrix rbf(const Matrix& D2, double alpha, double gamma) { return alpha * (-0.5 * gamma * D2).array().exp(); }

// The kernel blocks every sparse term starts from.
struct Blocks {
  Matrix D2mm, D2mn, Kmm, P;  // P = K_mn
  Matrix Kinv, Ainv, C;       // K_mm^-1, A^-1, K_mn T
  double logdet_kmm = 0, logdet_a = 0;
};

bool factor_blocks(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma, double beta,
                   Blocks& b, std::atomic<int>* jitter_events) {
  b.D2mm = squared_distances(U, U);
  b.D2mn = squared_distances(U, X);
  b.Kmm = rbf(b.D2mm, alpha, gamma);
  b.Kmm.diagonal().array() += kInducingJitter * alpha;
  b.P = rbf(b.D2mn, alpha, gamma);
  Matrix A = b.Kmm;
  A.noalias() += beta * b.P * b.P.transpose();
  double jitter = 0;
  if (!inverse_spd(b.Kmm, b.Kinv, &b.logdet_kmm, &jitter)) return false;
  if (jitter > 0 && jitter_events) ++*jitter_events;
  if (!inverse_spd(A, b.Ainv, &b.logdet_a, &jitter)) return false;
  if (jitter > 0 && jitter_events) ++*jitter_events;
  b.C.noalias() = b.P * T;
  return true;
}

}  // namespace

double sparse_gp_term(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma, double beta,
                      SparseGradient& g, std::atomic<int>& jitter_events) {
  const double N = static_cast<double>(X.rows()), D = static_cast<double>(T.cols());
  Blocks b;
  if (!factor_blocks(X, U, T, alpha, gamma, beta, b, &jitter_events)) return std::numeric_limits<double>::infinity();
  const Matrix S = b.P * b.P.transpose();
  const Matrix AC = b.Ainv * b.C;
  const Matrix B = AC * AC.transpose();
  const Matrix KinvS = b.Kinv * S;
  const double tt = T.squaredNorm(), cac = b.C.cwiseProduct(AC).sum(), tr_kinv_s = KinvS.trace();
  double value = 0.5 * D * (b.logdet_a - b.logdet_kmm - N * std::log(beta)) + 0.5 * beta * tt - 0.5 * beta * beta * cac +
                 0.5 * D * beta * (N * alpha - tr_kinv_s) + 0.5 * N * D * kLog2Pi;

  // dF/dK_mm and dF/dK_mn (both through A, C and the trace term), then chained to each parameter.
  Matrix Gmm = 0.5 * D * (b.Ainv - b.Kinv) + 0.5 * beta * beta * B;
  Gmm.noalias() += 0.5 * D * beta * KinvS * b.Kinv;
  Matrix M = D * beta * (b.Ainv - b.Kinv) + beta * beta * beta * B;
  Matrix Gp = M * b.P;
  Gp.noalias() -= beta * beta * AC * T.transpose();
  g.dT = beta * T;
  g.dT.noalias() -= beta * beta * b.P.transpose() * AC;

  Matrix Kmm_rbf = b.Kmm;
  Kmm_rbf.diagonal().array() -= kInducingJitter * alpha;
  const Matrix Hm = Gmm.cwiseProduct(Kmm_rbf), Hp = Gp.cwiseProduct(b.P);
  g.d_log_alpha = Gmm.cwiseProduct(b.Kmm).sum() + Hp.sum() + 0.5 * D * beta * N * alpha;
  g.d_log_gamma = -0.5 * gamma * (Hm.cwiseProduct(b.D2mm).sum() + Hp.cwiseProduct(b.D2mn).sum());
  const double d_beta = 0.5 * D * b.Ainv.cwiseProduct(S).sum() - 0.5 * D * N / beta + 0.5 * tt - beta * cac +
                        0.5 * beta * beta * B.cwiseProduct(S).sum() + 0.5 * D * N * alpha - 0.5 * D * tr_kinv_s;
  g.d_log_beta = beta * d_beta;
  g.dX.noalias() = -gamma * (Hp.colwise().sum().transpose().asDiagonal() * X - Hp.transpose() * U);
  g.dU.noalias() = -gamma * (Hp.rowwise().sum().asDiagonal() * U - Hp * X);
  g.dU.noalias() += -2.0 * gamma * (Hm.rowwise().sum().asDiagonal() * U - Hm * U);
  return value;
}

bool sparse_predictor_parts(const Matrix& X, const Matrix& U, const Matrix& T, double alpha, double gamma,
                            double beta, Matrix& variance_matrix, Matrix& mean_weights) {
  Blocks b;
  if (!factor_blocks(X, U, T, alpha, gamma, beta, b, nullptr)) return false;
  variance_matrix = b.Kinv - b.Ainv;
  mean_weights.noalias() = beta * b.Ainv * b.C;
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
  Matrix dX = Matrix::Zero(X.rows(), d_), dU = Matrix::Zero(m_, d_);
  Vector dw[2];
  double dhyper[2][3];
  double f = 0;
  int which = 0;
  for (auto [data, o] : {std::pair{&Y_, &py}, std::pair{&Z_, &pz}}) {
    const Vector w = o->log_w.array().exp();
    const Matrix T = *data * w.asDiagonal();
    SparseGradient g;
    f += sparse_gp_term(X, U, T, std::exp(o->log_alpha), std::exp(o->log_gamma), std::exp(o->log_beta), g,
                        jitter_events_);
    if (!std::isfinite(f)) return std::numeric_limits<double>::infinity();
    f -= static_cast<double>(X.rows()) * o->log_w.sum();
    dX += g.dX;
    dU += g.dU;
    dw[which] = T.cwiseProduct(g.dT).colwise().sum().transpose().array() - static_cast<double>(X.rows());
    dhyper[which][0] = g.d_log_alpha;
    dhyper[which][1] = g.d_log_gamma;
    dhyper[which][2] = g.d_log_beta;
    ++which;
  }
  for (int r : layout_.first_rows) {
    f += 0.5 * X.row(r).squaredNorm() / dyn_.first_point_var + 0.5 * d_ * (kLog2Pi + std::log(dyn_.first_point_var));
    dX.row(r) += X.row(r) / dyn_.first_point_var;
  }
  if (dyn_.enabled && !layout_.in_rows.empty()) {
    const Matrix Xin = gather_rows(X, layout_.in_rows), Xout = gather_rows(X, layout_.out_rows);
    SparseGradient g;
    f += sparse_gp_term(Xin, U, Xout, dyn_.alpha, dyn_.gamma, 1.0 / dyn_.noise, g, jitter_events_);
    if (!std::isfinite(f)) return std::numeric_limits<double>::infinity();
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
    for (int h = 0; h < 3; ++h) grad[k++] = dhyper[o][h];
    grad.segment(k, dw[o].size()) = dw[o];
    k += dw[o].size();
  }
  return f;
}

}  // namespace talkhead::gp
