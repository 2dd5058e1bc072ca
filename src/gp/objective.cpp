#include "gp/objective.hpp"

#include "core/parallel.hpp"
#include "gp/lapack.hpp"

#include <cmath>
#include <limits>

namespace talkhead::gp {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;


struct ObsGradient {
  double d_log_alpha = 0, d_log_gamma = 0, d_log_beta = 0;
  Vector d_log_w;
  Matrix dX;
};

// Gradient of a kernel term with respect to its inputs, given A = dL/dK o K_rbf.
void rbf_input_gradient(const Matrix& A, double gamma, const Matrix& X, Matrix& dX) {
  dX.resize(X.rows(), X.cols());
  dX.noalias() = A * X;
  dX -= A.rowwise().sum().asDiagonal() * X;
  dX *= 2.0 * gamma;
}

// Fills the lower triangle of K with alpha exp(-gamma/2 D2) and mirrors it, into K's memory.
void rbf_into(const Matrix& D2, double alpha, double gamma, Matrix& K) {
  const Eigen::Index n = D2.rows();
  K.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    K.col(j).tail(n - j) = alpha * (-0.5 * gamma * D2.col(j).tail(n - j)).array().exp();
  K.triangularView<Eigen::StrictlyUpper>() = K.transpose();
}

// -log P(Y | X) of eq. (5) and its gradient; w's matrices are reused between calls.
double observation_term(const Matrix& X, const Matrix& D2, const Matrix& Y, const ObsParams& p, TermWorkspace& w,
                        ObsGradient& g, std::atomic<int>& jitter_events) {
  const double alpha = std::exp(p.log_alpha), gamma = std::exp(p.log_gamma), beta = std::exp(p.log_beta);
  const Eigen::Index N = Y.rows(), D = Y.cols();
  rbf_into(D2, alpha, gamma, w.Krbf);
  w.K = w.Krbf;
  w.K.diagonal().array() += 1.0 / beta;
  double logdet = 0, jitter = 0;
  if (!inverse_spd(w.K, w.Kinv, &logdet, &jitter)) return std::numeric_limits<double>::infinity();
  if (jitter > 0) ++jitter_events;
  w.T = Y * p.log_w.array().exp().matrix().asDiagonal();
  w.KinvT.resize(N, D);
  w.KinvT.noalias() = w.Kinv * w.T;
  Vector quad = w.T.cwiseProduct(w.KinvT).colwise().sum();  // per dimension: y_d' K^-1 y_d (scaled)
  double value = 0.5 * D * logdet + 0.5 * quad.sum() - N * p.log_w.sum() + 0.5 * N * D * kLog2Pi;
  Matrix& G = w.K;  // K is no longer needed: dL/dK in its place
  G = 0.5 * D * w.Kinv;
  G.noalias() -= 0.5 * w.KinvT * w.KinvT.transpose();
  g.d_log_beta = -G.trace() / beta;
  G.array() *= w.Krbf.array();  // A = dL/dK o K_rbf: shared by the alpha, gamma and X gradients
  g.d_log_alpha = G.sum();
  g.d_log_gamma = -0.5 * gamma * G.cwiseProduct(D2).sum();
  g.d_log_w = quad.array() - static_cast<double>(N);
  rbf_input_gradient(G, gamma, X, g.dX);
  return value;
}

// -log P(X | dynamics) of eq. (7) plus the first-point prior, accumulating into dX.
double dynamics_term(const Matrix& X, const SequenceLayout& layout, const DynamicsParams& dyn, TermWorkspace& w,
                     Matrix& dX, std::atomic<int>& jitter_events) {
  const Eigen::Index d = X.cols();
  double value = first_point_prior(X, layout, dyn.first_point_var, dX);
  if (!dyn.enabled || layout.in_rows.empty()) return value;
  const Matrix Xin = gather_rows(X, layout.in_rows), Xout = gather_rows(X, layout.out_rows);
  const Eigen::Index n = Xin.rows();
  w.D2 = squared_distances(Xin, Xin);
  rbf_into(w.D2, dyn.alpha, dyn.gamma, w.Krbf);
  w.K = w.Krbf;
  if (dyn.linear > 0) w.K.noalias() += dyn.linear * Xin * Xin.transpose();
  w.K.diagonal().array() += dyn.noise;
  double logdet = 0, jitter = 0;
  if (!inverse_spd(w.K, w.Kinv, &logdet, &jitter)) return std::numeric_limits<double>::infinity();
  if (jitter > 0) ++jitter_events;
  w.KinvT.resize(n, d);
  w.KinvT.noalias() = w.Kinv * Xout;
  value += 0.5 * d * logdet + 0.5 * Xout.cwiseProduct(w.KinvT).sum() + 0.5 * n * d * kLog2Pi;
  Matrix& G = w.K;
  G = 0.5 * d * w.Kinv;
  G.noalias() -= 0.5 * w.KinvT * w.KinvT.transpose();
  Matrix dXin;
  if (dyn.linear > 0) {
    dXin.noalias() = 2.0 * dyn.linear * G * Xin;
    G.array() *= w.Krbf.array();
    Matrix rbf_part;
    rbf_input_gradient(G, dyn.gamma, Xin, rbf_part);
    dXin += rbf_part;
  } else {
    G.array() *= w.Krbf.array();
    rbf_input_gradient(G, dyn.gamma, Xin, dXin);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    dX.row(layout.in_rows[i]) += dXin.row(i);
    dX.row(layout.out_rows[i]) += w.KinvT.row(i);
  }
  return value;
}

}  // namespace

Matrix gather_rows(const Matrix& X, const std::vector<int>& rows) {
  Matrix out(rows.size(), X.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(i) = X.row(rows[i]);
  return out;
}

double first_point_prior(const Matrix& X, const SequenceLayout& layout, double variance, Matrix& dX) {
  double value = 0.0;
  for (int r : layout.first_rows) {
    value += 0.5 * X.row(r).squaredNorm() / variance + 0.5 * X.cols() * (kLog2Pi + std::log(variance));
    dX.row(r) += X.row(r) / variance;
  }
  return value;
}

void put_observation_params(const ObsParams& y, const ObsParams& z, Vector& p, Eigen::Index& k) {
  for (const ObsParams* o : {&y, &z}) {
    p[k++] = o->log_alpha;
    p[k++] = o->log_gamma;
    p[k++] = o->log_beta;
    p.segment(k, o->log_w.size()) = o->log_w;
    k += o->log_w.size();
  }
}

void get_observation_params(const Vector& p, Eigen::Index audio_dims, Eigen::Index visual_dims, ObsParams& y,
                            ObsParams& z, Eigen::Index& k) {
  for (auto [o, D] : {std::pair{&y, audio_dims}, std::pair{&z, visual_dims}}) {
    o->log_alpha = p[k++];
    o->log_gamma = p[k++];
    o->log_beta = p[k++];
    o->log_w = p.segment(k, D);
    k += D;
  }
}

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
  parallel_for(n, [&](Eigen::Index j) {
    K.col(j).tail(n - j) = alpha * (-0.5 * gamma * D2.col(j).tail(n - j)).array().exp();
  });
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
  put_observation_params(y, z, p, k);
  return p;
}

void SgpdmObjective::unpack(const Vector& p, Matrix& X, ObsParams& y, ObsParams& z) const {
  const Eigen::Index N = Y_.rows();
  X.resize(N, d_);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < d_; ++j) X(i, j) = p[k++];
  get_observation_params(p, Y_.cols(), Z_.cols(), y, z, k);
}

double SgpdmObjective::operator()(const Vector& p, Vector& grad) const {
  Matrix X;
  ObsParams py, pz;
  unpack(p, X, py, pz);
  work_[0].D2 = squared_distances(X, X);
  const Matrix& D2 = work_[0].D2;
  ObsGradient g[2];
  double value[2];
  const Matrix* data[2] = {&Y_, &Z_};
  const ObsParams* obs[2] = {&py, &pz};
  // The two observation terms are independent: one per thread, each with serial BLAS, so that
  // the result does not depend on the number of threads (a threaded BLAS rounds differently).
  // Inside an outer parallel loop (one model per state) this runs on that loop's thread.
  SerialBlas serial;
  std::exception_ptr errors[2];  // nothing may leave the parallel region
#pragma omp parallel for schedule(static, 1) num_threads(2)
  for (int k = 0; k < 2; ++k) {
    try {
      value[k] = observation_term(X, D2, *data[k], *obs[k], work_[k], g[k], jitter_events_);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  double f = value[0] + value[1];
  grad.setZero(size());
  if (!std::isfinite(f)) return std::numeric_limits<double>::infinity();
  Matrix dX = g[0].dX + g[1].dX;
  f += dynamics_term(X, layout_, dyn_, work_[2], dX, jitter_events_);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < d_; ++j) grad[k++] = dX(i, j);
  for (const ObsGradient* o : {&g[0], &g[1]}) {
    grad[k++] = o->d_log_alpha;
    grad[k++] = o->d_log_gamma;
    grad[k++] = o->d_log_beta;
    grad.segment(k, o->d_log_w.size()) = o->d_log_w;
    k += o->d_log_w.size();
  }
  return f;
}

}  // namespace talkhead::gp
