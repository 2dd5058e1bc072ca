#include "gp/objective.hpp"

#include "gp/lapack.hpp"

#include <cmath>
#include <limits>

namespace talkhead::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;

Matrix gather_rows(const Matrix& X, const std::vector<int>& rows) {
  Matrix out(rows.size(), X.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(i) = X.row(rows[i]);
  return out;
}

// Log-determinant and inverse of K, from its Cholesky factor (LAPACK).
struct Factored {
  bool ok = false;
  double logdet = 0;
  Matrix inverse;
};

Factored factor(const Matrix& K, std::atomic<int>& jitter_events) {
  Factored f;
  double jitter = 0;
  f.ok = inverse_spd(K, f.inverse, &f.logdet, &jitter);
  if (jitter > 0) ++jitter_events;
  return f;
}

// Gradient of a kernel term with respect to its inputs, given A = dL/dK o K_rbf.
void rbf_input_gradient(const Matrix& A, double gamma, const Matrix& X, Matrix& dX) {
  dX.noalias() = -2.0 * gamma * (A.rowwise().sum().asDiagonal() * X - A * X);
}

struct ObsGradient {
  double d_log_alpha = 0, d_log_gamma = 0, d_log_beta = 0;
  Vector d_log_w;
  Matrix dX;
};

// -log P(Y | X) of eq. (5) and its gradient.
double observation_term(const Matrix& X, const Matrix& D2, const Matrix& Y, const ObsParams& p, ObsGradient& g,
                        std::atomic<int>& jitter_events) {
  const double alpha = std::exp(p.log_alpha), gamma = std::exp(p.log_gamma), beta = std::exp(p.log_beta);
  const Eigen::Index N = Y.rows(), D = Y.cols();
  Matrix Krbf = rbf_from_distances(D2, alpha, gamma);
  Matrix K = Krbf;
  K.diagonal().array() += 1.0 / beta;
  Factored f = factor(K, jitter_events);
  if (!f.ok) return std::numeric_limits<double>::infinity();
  Vector w = p.log_w.array().exp();
  Matrix Yw = Y * w.asDiagonal();
  Matrix KinvY = f.inverse * Yw;
  Vector quad = Yw.cwiseProduct(KinvY).colwise().sum();  // per dimension: y_d' K^-1 y_d (scaled)
  double value = 0.5 * D * f.logdet + 0.5 * quad.sum() - N * p.log_w.sum() + 0.5 * N * D * kLog2Pi;
  Matrix G = 0.5 * D * f.inverse;
  G.noalias() -= 0.5 * KinvY * KinvY.transpose();  // dL/dK
  const Matrix A = G.cwiseProduct(Krbf);  // shared by the alpha, gamma and X gradients
  g.d_log_alpha = A.sum();
  g.d_log_gamma = -0.5 * gamma * A.cwiseProduct(D2).sum();
  g.d_log_beta = -G.trace() / beta;
  g.d_log_w = quad.array() - static_cast<double>(N);
  rbf_input_gradient(A, gamma, X, g.dX);
  return value;
}

// -log P(X | dynamics) of eq. (7) plus the first-point prior, accumulating into dX.
double dynamics_term(const Matrix& X, const SequenceLayout& layout, const DynamicsParams& dyn, Matrix& dX,
                     std::atomic<int>& jitter_events) {
  const Eigen::Index d = X.cols();
  double value = 0.0;
  for (int r : layout.first_rows) {
    value += 0.5 * X.row(r).squaredNorm() / dyn.first_point_var + 0.5 * d * (kLog2Pi + std::log(dyn.first_point_var));
    dX.row(r) += X.row(r) / dyn.first_point_var;
  }
  if (!dyn.enabled || layout.in_rows.empty()) return value;
  Matrix Xin = gather_rows(X, layout.in_rows), Xout = gather_rows(X, layout.out_rows);
  const Eigen::Index n = Xin.rows();
  Matrix D2 = squared_distances(Xin, Xin);
  Matrix Krbf = rbf_from_distances(D2, dyn.alpha, dyn.gamma);
  Matrix K = Krbf;
  if (dyn.linear > 0) K.noalias() += dyn.linear * Xin * Xin.transpose();
  K.diagonal().array() += dyn.noise;
  Factored f = factor(K, jitter_events);
  if (!f.ok) return std::numeric_limits<double>::infinity();
  Matrix KinvX = f.inverse * Xout;
  value += 0.5 * d * f.logdet + 0.5 * Xout.cwiseProduct(KinvX).sum() + 0.5 * n * d * kLog2Pi;
  Matrix G = 0.5 * d * f.inverse;
  G.noalias() -= 0.5 * KinvX * KinvX.transpose();
  Matrix dXin;
  rbf_input_gradient(G.cwiseProduct(Krbf), dyn.gamma, Xin, dXin);
  if (dyn.linear > 0) dXin.noalias() += 2.0 * dyn.linear * G * Xin;
  for (Eigen::Index i = 0; i < n; ++i) {
    dX.row(layout.in_rows[i]) += dXin.row(i);
    dX.row(layout.out_rows[i]) += KinvX.row(i);
  }
  return value;
}

}  // namespace

SequenceLayout::SequenceLayout(std::vector<int> l) : lengths(std::move(l)) {
  int start = 0;
  for (int len : lengths) {
    first_rows.push_back(start);
    for (int t = 1; t < len; ++t) {
      in_rows.push_back(start + t - 1);
      out_rows.push_back(start + t);
    }
    start += len;
  }
}

int SequenceLayout::total() const {
  int n = 0;
  for (int l : lengths) n += l;
  return n;
}

Matrix rbf_from_distances(const Matrix& D2, double alpha, double gamma) {
  const Eigen::Index n = D2.rows();
  Matrix K(n, n);
#pragma omp parallel for schedule(static)
  for (Eigen::Index j = 0; j < n; ++j)
    K.col(j).tail(n - j) = alpha * (-0.5 * gamma * D2.col(j).tail(n - j)).array().exp();
  K.triangularView<Eigen::StrictlyUpper>() = K.transpose();
  return K;
}

Matrix squared_distances(const Matrix& A, const Matrix& B) {
  Matrix D = (-2.0 * A * B.transpose());
  D.colwise() += A.rowwise().squaredNorm();
  D.rowwise() += B.rowwise().squaredNorm().transpose();
  return D.cwiseMax(0.0);
}

SgpdmObjective::SgpdmObjective(const Matrix& Y, const Matrix& Z, SequenceLayout layout, int latent_dim,
                               DynamicsParams dynamics)
    : Y_(Y), Z_(Z), layout_(std::move(layout)), d_(latent_dim), dyn_(dynamics) {}

Eigen::Index SgpdmObjective::size() const { return Y_.rows() * d_ + 6 + Y_.cols() + Z_.cols(); }

Vector SgpdmObjective::pack(const Matrix& X, const ObsParams& y, const ObsParams& z) const {
  Vector p(size());
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < d_; ++j) p[k++] = X(i, j);
  for (const ObsParams* o : {&y, &z}) {
    p[k++] = o->log_alpha;
    p[k++] = o->log_gamma;
    p[k++] = o->log_beta;
    p.segment(k, o->log_w.size()) = o->log_w;
    k += o->log_w.size();
  }
  return p;
}

void SgpdmObjective::unpack(const Vector& p, Matrix& X, ObsParams& y, ObsParams& z) const {
  const Eigen::Index N = Y_.rows();
  X.resize(N, d_);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < d_; ++j) X(i, j) = p[k++];
  for (auto [o, D] : {std::pair{&y, Y_.cols()}, std::pair{&z, Z_.cols()}}) {
    o->log_alpha = p[k++];
    o->log_gamma = p[k++];
    o->log_beta = p[k++];
    o->log_w = p.segment(k, D);
    k += D;
  }
}

double SgpdmObjective::operator()(const Vector& p, Vector& grad) const {
  Matrix X;
  ObsParams py, pz;
  unpack(p, X, py, pz);
  Matrix D2 = squared_distances(X, X);
  ObsGradient gy, gz;
  double f = observation_term(X, D2, Y_, py, gy, jitter_events_);
  f += observation_term(X, D2, Z_, pz, gz, jitter_events_);
  grad.setZero(size());
  if (!std::isfinite(f)) return std::numeric_limits<double>::infinity();
  Matrix dX = gy.dX + gz.dX;
  f += dynamics_term(X, layout_, dyn_, dX, jitter_events_);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < d_; ++j) grad[k++] = dX(i, j);
  for (const ObsGradient* g : {&gy, &gz}) {
    grad[k++] = g->d_log_alpha;
    grad[k++] = g->d_log_gamma;
    grad[k++] = g->d_log_beta;
    grad.segment(k, g->d_log_w.size()) = g->d_log_w;
    k += g->d_log_w.size();
  }
  return f;
}

}  // namespace talkhead::gp
