// SGPDM training, initialisation and inference.
#include "gp/sgpdm.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "gp/sparse_objective.hpp"

namespace talkhead::gp {
namespace {

// Top-d principal component scores of centred A, each scaled to unit variance.
Matrix pca_scores(const Matrix& A, int d) {
  Matrix C = A.transpose() * A / std::max<Eigen::Index>(1, A.rows() - 1);
  Eigen::SelfAdjointEigenSolver<Matrix> eig(C);
  Matrix S = Matrix::Zero(A.rows(), d);
  const Eigen::Index D = A.cols();
  for (int j = 0; j < d && j < D; ++j) {
    Vector v = eig.eigenvectors().col(D - 1 - j);  // eigenvalues ascend
    // a deterministic sign: the largest loading is positive
    Eigen::Index imax;
    v.cwiseAbs().maxCoeff(&imax);
    if (v[imax] < 0) v = -v;
    S.col(j) = A * v;
    double sd = std::sqrt(S.col(j).squaredNorm() / std::max<Eigen::Index>(1, A.rows() - 1));
    if (sd > 1e-12) S.col(j) /= sd;
  }
  return S;
}

Matrix inverse_sqrt(const Matrix& C) {
  Eigen::SelfAdjointEigenSolver<Matrix> eig(C);
  Vector ev = eig.eigenvalues().cwiseMax(1e-10 * std::max(1.0, eig.eigenvalues().maxCoeff()));
  return eig.eigenvectors() * ev.cwiseInverse().cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

Matrix cca_scores(const Matrix& Y, const Matrix& Z, int d) {
  const double n = std::max<Eigen::Index>(1, Y.rows() - 1);
  Matrix Cyy = Y.transpose() * Y / n, Czz = Z.transpose() * Z / n, Cyz = Y.transpose() * Z / n;
  Cyy.diagonal().array() += 1e-6 * Cyy.diagonal().mean();  // regularised for short sequences
  Czz.diagonal().array() += 1e-6 * Czz.diagonal().mean();
  Matrix Wy = inverse_sqrt(Cyy), Wz = inverse_sqrt(Czz);
  Eigen::JacobiSVD<Matrix> svd(Wy * Cyz * Wz, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const int k = std::min<int>(d, static_cast<int>(svd.singularValues().size()));
  Matrix S = Matrix::Zero(Y.rows(), d);
  S.leftCols(k) = 0.5 * (Y * Wy * svd.matrixU().leftCols(k) + Z * Wz * svd.matrixV().leftCols(k));
  return S;
}

void require_finite_matrix(const Matrix& M, const std::string& origin, const char* what) {
  if (!M.allFinite()) throw InputError(origin, std::string("non-finite values in ") + what);
}

}  // namespace

Matrix initial_latent(const Matrix& Y, const Matrix& Z, int d, LatentInit how) {
  if (how == LatentInit::cca) return cca_scores(Y, Z, d);
  Matrix Sy = pca_scores(Y, d), Sz = pca_scores(Z, d);
  // PCA signs are arbitrary per space: align each visual component with its audio one
  // before averaging, so that they do not cancel.
  for (int j = 0; j < d; ++j)
    if (Sy.col(j).dot(Sz.col(j)) < 0) Sz.col(j) = -Sz.col(j);
  return 0.5 * (Sy + Sz);
}

void SgpdmOptions::validate() const {
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (latent_dim < 1 || latent_dim > 64) throw InputError("options", "latent dimension must be in 1..64");
  if (!positive(dynamics_snr)) throw InputError("options", "dynamics signal-to-noise ratio must be positive");
  if (!positive(dynamics_inv_width)) throw InputError("options", "dynamics kernel width must be positive");
  if (!positive(first_point_var)) throw InputError("options", "first-point variance must be positive");
  if (!(dynamics_linear >= 0) || !std::isfinite(dynamics_linear))
    throw InputError("options", "linear dynamics variance must be >= 0");
  if (inducing < 0) throw InputError("options", "the number of inducing points must be >= 0");
  if (inducing > 0 && back_constraints)
    throw InputError("options", "back-constraints are for exact SGPDMs (no inducing points)");
  if (inducing > 0 && dynamics_linear > 0)
    throw InputError("options", "sparse SGPDMs (inducing points) have no linear dynamics kernel");
  if (optimise.max_iterations < 0 || inference.max_iterations < 0)
    throw InputError("options", "iteration counts must be >= 0");
}

namespace {

constexpr double kIgnoredLogWeight = -50;  // w ~ 2e-22: the column has no say in any distance

std::vector<Eigen::Index> varying_columns(const Matrix& centred) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index c = 0; c < centred.cols(); ++c)
    if (centred.col(c).cwiseAbs().maxCoeff() > 1e-8) out.push_back(c);
  return out;
}

// M of the initial latent points, evenly spaced through the data (sentences in order), as the
// inducing points' start.
Matrix initial_inducing(const Matrix& X0, int M) {
  Matrix U(M, X0.cols());
  for (int i = 0; i < M; ++i) U.row(i) = X0.row(static_cast<Eigen::Index>((i + 0.5) * X0.rows() / M));
  return U;
}

// Parameters of the varying columns' problem, widened to every column.
ObsParams with_all_columns(ObsParams p, const std::vector<Eigen::Index>& used, Eigen::Index columns) {
  Vector w = Vector::Constant(columns, kIgnoredLogWeight);
  for (std::size_t j = 0; j < used.size(); ++j) w[used[j]] = p.log_w[static_cast<Eigen::Index>(j)];
  p.log_w = w;
  return p;
}

}  // namespace

Sgpdm Sgpdm::train(const Matrix& Y, const Matrix& Z, const std::vector<int>& lengths, const SgpdmOptions& options,
                   const std::string& origin, TrainReport* report) {
  options.validate();
  if (Y.rows() != Z.rows()) throw InputError(origin, "audio and visual data have different numbers of frames");
  if (Y.rows() < 2) throw InputError(origin, "an SGPDM needs at least 2 frames");
  int total = 0;
  for (int l : lengths) {
    if (l < 1) throw InputError(origin, "sequence lengths must be >= 1");
    total += l;
  }
  if (total != Y.rows()) throw InputError(origin, "sequence lengths do not add up to the number of frames");
  require_finite_matrix(Y, origin, "audio data");
  require_finite_matrix(Z, origin, "visual data");

  Sgpdm m;
  m.options_ = options;
  m.lengths_ = lengths;
  m.y_mean_ = Y.colwise().mean();
  m.z_mean_ = Z.colwise().mean();
  m.Y_ = Y.rowwise() - m.y_mean_;
  m.Z_ = Z.rowwise() - m.z_mean_;
  const int d = options.latent_dim;
  m.dyn_.enabled = options.dynamics;
  m.dyn_.alpha = 1.0;
  m.dyn_.gamma = options.dynamics_inv_width;
  m.dyn_.noise = 1.0 / options.dynamics_snr;
  m.dyn_.linear = options.dynamics_linear;
  m.dyn_.first_point_var = options.first_point_var;

  Matrix X0 = initial_latent(m.Y_, m.Z_, d, options.init);
  auto init_params = [&](const Matrix& A) {
    ObsParams p;
    Vector sd = (A.colwise().squaredNorm() / std::max<Eigen::Index>(1, A.rows() - 1)).cwiseSqrt().transpose();
    p.log_w = sd.cwiseMax(1e-8).cwiseInverse().array().log();  // scaled data has unit variance
    p.log_alpha = 0.0;
    p.log_gamma = std::log(1.0 / d);
    p.log_beta = std::log(100.0);
    return p;
  };
  // A column constant over this model's data tells it nothing and makes the likelihood
  // unbounded (its weight grows without limit, -N log w_d). Such columns are left out of the
  // optimisation and weighted ~0, so inference ignores them too (a viseme-context class a state
  // never saw, for instance).
  const auto ya = varying_columns(m.Y_), za = varying_columns(m.Z_);
  if (ya.empty() || za.empty()) throw InputError(origin, "audio or visual data is constant");
  const Matrix Yv = m.Y_(Eigen::all, ya), Zv = m.Z_(Eigen::all, za);
  const bool sparse = options.inducing > 0 && Y.rows() > options.inducing;
  TrainReport r;
  ObsParams py, pz;
  auto run = [&](const auto& objective, Vector& p) {
    Vector grad;
    r.initial_objective = objective(p, grad);
    if (!std::isfinite(r.initial_objective))
      throw InputError(origin, "SGPDM objective is not finite at the initial point");
    r.optimiser = minimise(options.optimiser, std::cref(objective), p, options.optimise);
    r.final_objective = r.optimiser.f;
    r.jitter_events = objective.jitter_events();
    if (!p.allFinite() || !std::isfinite(r.final_objective))
      throw InputError(origin, "SGPDM training diverged (non-finite parameters)");
  };
  // With back-constraints the optimiser moves the weights A of X = K A instead of X.
  struct Constrained {
    const SgpdmObjective& inner;
    Objective f;
    double operator()(const Vector& q, Vector& g) const { return f(q, g); }
    int jitter_events() const { return inner.jitter_events(); }
  };
  if (sparse) {
    SparseSgpdmObjective objective(Yv, Zv, SequenceLayout(lengths), d, options.inducing, m.dyn_);
    Vector p = objective.pack(X0, initial_inducing(X0, options.inducing), init_params(Yv), init_params(Zv));
    run(objective, p);
    objective.unpack(p, m.X_, m.U_, py, pz);
  } else if (options.back_constraints) {
    SgpdmObjective objective(Yv, Zv, SequenceLayout(lengths), d, m.dyn_);
    m.back_ = BackConstraint::over(m.Y_);
    const Matrix A0 = m.back_.weights_for(X0);
    Vector q = objective.pack(A0, init_params(Yv), init_params(Zv));  // A in X's place
    const Objective inner = std::cref(objective);
    run(Constrained{objective, m.back_.constrain(inner, d)}, q);
    Matrix A;
    objective.unpack(q, A, py, pz);
    m.X_ = m.back_.latent(A);
    m.back_.set_weights(std::move(A));
  } else {
    SgpdmObjective objective(Yv, Zv, SequenceLayout(lengths), d, m.dyn_);
    Vector p = objective.pack(X0, init_params(Yv), init_params(Zv));
    run(objective, p);
    objective.unpack(p, m.X_, py, pz);
  }
  m.py_ = with_all_columns(py, ya, m.Y_.cols());
  m.pz_ = with_all_columns(pz, za, m.Z_.cols());
  m.build_predictors();
  if (report) *report = r;
  return m;
}

void Sgpdm::build_predictors() {
  // Serial BLAS: the factorisations come out bit-identical wherever the model is built or
  // loaded (threaded BLAS sums in another order), so synthesis is reproducible.
  SerialBlas serial;
  build_data_views();
  auto make = [&](const Matrix& inputs, const Matrix& targets, double alpha, double gamma, double noise) {
    if (U_.rows() == 0) return GpPredictor(inputs, targets, alpha, gamma, noise);
    Matrix variance_matrix, mean_weights;
    if (!sparse_predictor_parts(inputs, U_, targets, alpha, gamma, 1.0 / noise, variance_matrix, mean_weights))
      throw std::runtime_error("sparse GP kernel matrix is not positive definite");
    return GpPredictor::from_parts(U_, std::move(variance_matrix), std::move(mean_weights), alpha, gamma, noise);
  };
  auto observation = [&](const Matrix& A, const ObsParams& p) {
    Matrix scaled = A * p.log_w.array().exp().matrix().asDiagonal();
    return make(X_, scaled, std::exp(p.log_alpha), std::exp(p.log_gamma), std::exp(-p.log_beta));
  };
  audio_ = observation(Y_, py_);
  visual_ = observation(Z_, pz_);
  dynamics_.reset();
  Matrix Xin;
  const Matrix Xout = dynamics_targets(&Xin);
  if (Xout.rows() == 0) return;
  if (U_.rows() == 0)
    dynamics_.emplace(Xin, Xout, dyn_.alpha, dyn_.gamma, dyn_.noise, dyn_.linear);
  else
    dynamics_.emplace(make(Xin, Xout, dyn_.alpha, dyn_.gamma, dyn_.noise));
}

// The dynamics' training pairs (x_t-1 into *inputs, x_t returned); none without dynamics.
Matrix Sgpdm::dynamics_targets(Matrix* inputs) const {
  SequenceLayout layout(lengths_);
  if (!dyn_.enabled || layout.in_rows.empty()) {
    inputs->resize(0, X_.cols());
    return Matrix(0, X_.cols());
  }
  const auto n = static_cast<Eigen::Index>(layout.in_rows.size());
  inputs->resize(n, X_.cols());
  Matrix out(n, X_.cols());
  for (Eigen::Index i = 0; i < n; ++i) {
    inputs->row(i) = X_.row(layout.in_rows[i]);
    out.row(i) = X_.row(layout.out_rows[i]);
  }
  return out;
}

// What inference reads besides the predictors, cheap to derive from the data (not stored).
void Sgpdm::build_data_views() {
  Y_scaled_ = Y_ * py_.log_w.array().exp().matrix().asDiagonal();
  build_first_point_prior();
}

void Sgpdm::adopt_predictors(PredictorParts audio, PredictorParts visual, std::optional<PredictorParts> dynamics) {
  build_data_views();
  const bool sparse = U_.rows() > 0;
  auto adopt = [&](PredictorParts& p, const Matrix& inputs, Eigen::Index targets, double alpha, double gamma,
                   double noise, double linear) {
    const Matrix& basis = sparse ? U_ : inputs;
    if (p.variance.rows() != basis.rows() || p.variance.cols() != basis.rows() || p.weights.rows() != basis.rows() ||
        p.weights.cols() != targets)
      throw std::invalid_argument("has a predictor of another size than its data");
    return GpPredictor::from_parts(basis, std::move(p.variance), std::move(p.weights), alpha, gamma, noise, linear);
  };
  auto observation = [&](PredictorParts& p, const ObsParams& o, Eigen::Index targets) {
    return adopt(p, X_, targets, std::exp(o.log_alpha), std::exp(o.log_gamma), std::exp(-o.log_beta), 0.0);
  };
  audio_ = observation(audio, py_, Y_.cols());
  visual_ = observation(visual, pz_, Z_.cols());
  dynamics_.reset();
  Matrix Xin;
  const Matrix Xout = dynamics_targets(&Xin);
  if ((Xout.rows() > 0) != dynamics.has_value()) throw std::invalid_argument("has a dynamics predictor that does not match its options");
  if (dynamics)
    dynamics_.emplace(adopt(*dynamics, Xin, X_.cols(), dyn_.alpha, dyn_.gamma, dyn_.noise, sparse ? 0.0 : dyn_.linear));
}

void Sgpdm::build_first_point_prior() {
  const Eigen::Index d = X_.cols();
  Matrix starts(static_cast<Eigen::Index>(lengths_.size()), d);
  Eigen::Index row = 0;
  for (std::size_t s = 0; s < lengths_.size(); ++s) {
    starts.row(static_cast<Eigen::Index>(s)) = X_.row(row);
    row += lengths_[s];
  }
  first_mean_ = starts.colwise().mean().transpose();
  const Eigen::VectorXd all_var =
      (X_.rowwise() - X_.colwise().mean()).colwise().squaredNorm().transpose() / static_cast<double>(X_.rows());
  Eigen::VectorXd var = (starts.rowwise() - first_mean_.transpose()).colwise().squaredNorm().transpose() /
                        static_cast<double>(starts.rows());
  var = var.cwiseMax(0.1 * all_var).cwiseMax(1e-6);
  first_inv_var_ = var.cwiseInverse();
}

double Sgpdm::first_point_nll(const Eigen::VectorXd& x, Eigen::VectorXd* gx) const {
  const Eigen::VectorXd r = x - first_mean_;
  if (gx) *gx += r.cwiseProduct(first_inv_var_);
  return 0.5 * r.cwiseProduct(first_inv_var_).dot(r);
}

Eigen::VectorXd Sgpdm::nearest_latent(const Eigen::VectorXd& y) const {
  Eigen::RowVectorXd w = py_.log_w.array().exp().transpose();
  Eigen::RowVectorXd target = (y.transpose() - y_mean_).cwiseProduct(w);
  Eigen::Index best;
  (Y_scaled_.rowwise() - target).rowwise().squaredNorm().minCoeff(&best);
  return X_.row(best).transpose();
}

Eigen::VectorXd Sgpdm::start_latent(const Eigen::VectorXd& y) const {
  if (!back_.enabled()) return nearest_latent(y);
  return back_.map(y - y_mean_.transpose());
}

double Sgpdm::audio_nll(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Eigen::VectorXd* gx) const {
  Eigen::VectorXd t = (y - y_mean_.transpose()).cwiseProduct(py_.log_w.array().exp().matrix());
  return audio_.nll(x, t, gx, nullptr);
}

double Sgpdm::visual_nll(const Eigen::VectorXd& x, const Eigen::VectorXd& z, Eigen::VectorXd* gx) const {
  Eigen::VectorXd t = (z - z_mean_.transpose()).cwiseProduct(pz_.log_w.array().exp().matrix());
  return visual_.nll(x, t, gx, nullptr);
}

double Sgpdm::dynamics_nll(const Eigen::VectorXd& prev, const Eigen::VectorXd& next, Eigen::VectorXd* gprev,
                           Eigen::VectorXd* gnext) const {
  if (!dynamics_) return 0.0;
  return dynamics_->nll(prev, next, gprev, gnext);
}

namespace {
OptimiseOptions with_iterations(OptimiseOptions o, int iterations) {
  if (iterations > 0) o.max_iterations = iterations;
  return o;
}
}  // namespace

Eigen::VectorXd Sgpdm::optimise_point(const Eigen::VectorXd& y, const Eigen::VectorXd& x0,
                                      const VisualConstraint* c, int iterations, bool first_prior) const {
  Objective f = [&](const Vector& x, Vector& g) {
    g.setZero(x.size());
    double v = audio_nll(x, y, &g);
    if (c) v += visual_nll(x, c->z, &g);
    if (first_prior) v += first_point_nll(x, &g);
    return v;
  };
  Vector x = x0;
  minimise(options_.optimiser, f, x, with_iterations(options_.inference, iterations));
  return x;
}

Matrix Sgpdm::optimise_sequence(const Matrix& Y, const Matrix& X0, const VisualConstraint* c,
                                int iterations, bool first_prior) const {
  const Eigen::Index T = Y.rows(), d = X_.cols();
  Objective f = [&](const Vector& p, Vector& g) {
    g.setZero(p.size());
    double v = 0.0;
    for (Eigen::Index t = 0; t < T; ++t) {
      Vector gx = Vector::Zero(d);
      v += audio_nll(p.segment(t * d, d), Y.row(t).transpose(), &gx);
      if (c && c->at == t) v += visual_nll(p.segment(t * d, d), c->z, &gx);
      if (first_prior && t == 0) v += first_point_nll(p.segment(0, d), &gx);
      g.segment(t * d, d) += gx;
      if (t > 0 && dynamics_) {
        Vector gp = Vector::Zero(d), gn = Vector::Zero(d);
        v += dynamics_nll(p.segment((t - 1) * d, d), p.segment(t * d, d), &gp, &gn);
        g.segment((t - 1) * d, d) += gp;
        g.segment(t * d, d) += gn;
      }
    }
    return v;
  };
  Vector p(T * d);
  for (Eigen::Index t = 0; t < T; ++t) p.segment(t * d, d) = X0.row(t).transpose();
  minimise(options_.optimiser, f, p, with_iterations(options_.inference, iterations));
  Matrix X(T, d);
  for (Eigen::Index t = 0; t < T; ++t) X.row(t) = p.segment(t * d, d).transpose();
  return X;
}

Eigen::VectorXd Sgpdm::predict_visual(const Eigen::VectorXd& x) const {
  return visual_.mean(x).cwiseQuotient(pz_.log_w.array().exp().matrix()) + z_mean_.transpose();
}

Eigen::VectorXd Sgpdm::predict_next(const Eigen::VectorXd& x) const { return dynamics_ ? dynamics_->mean(x) : x; }

}  // namespace talkhead::gp
