#include "gp/optimise.hpp"

#include <dlib/optimization.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace talkhead::gp {
namespace {

// dlib stop strategy: an iteration limit and a relative objective-change tolerance.
struct RelativeDeltaStop {
  double tol;
  int max_iter;
  int* iters;
  double prev = std::numeric_limits<double>::infinity();
  template <typename T>
  bool should_continue_search(const T&, double f, const T&) {
    ++*iters;
    bool go = *iters <= max_iter && !(std::abs(prev - f) < tol * std::max(1.0, std::abs(f)));
    prev = f;
    return go;
  }
};

}  // namespace

OptimiseResult minimise_scg(const Objective& fun, Eigen::VectorXd& x, const OptimiseOptions& o) {
  // Notation follows Moller's paper and Netlab's scg.m.
  const double sigma0 = 1e-4, lambda_min = 1e-15, lambda_max = 1e100;
  const Eigen::Index n = x.size();
  OptimiseResult r;
  Eigen::VectorXd grad(n), gnew(n), gplus(n);
  double fold = fun(x, grad);
  r.evaluations = 1;
  Eigen::VectorXd gradold = grad, d = -grad, xnew(n), xplus(n);
  double lambda = 1.0, fnow = fold;
  bool success = true;
  int nsuccess = 0;
  double mu = 0, kappa = 0, sigma = 0, gamma = 0, alpha = 0, delta = 0;
  for (r.iterations = 1; r.iterations <= o.max_iterations; ++r.iterations) {
    if (success) {
      mu = d.dot(grad);
      if (mu >= 0) {  // not a descent direction: restart along the negative gradient
        d = -grad;
        mu = d.dot(grad);
      }
      kappa = d.dot(d);
      if (kappa < std::numeric_limits<double>::epsilon()) {
        r.converged = true;
        break;
      }
      sigma = sigma0 / std::sqrt(kappa);
      xplus = x + sigma * d;
      fun(xplus, gplus);
      ++r.evaluations;
      gamma = d.dot(gplus - grad) / sigma;
      // No curvature where the objective is not finite: the step is then the trust region's
      // alone (delta = lambda kappa), and shrinks as lambda grows, instead of NaN for ever.
      if (!std::isfinite(gamma)) gamma = 0;
    }
    delta = gamma + lambda * kappa;  // scaled curvature along d
    if (delta <= 0) {
      delta = lambda * kappa;
      lambda = lambda - gamma / kappa;
    }
    alpha = -mu / delta;
    xnew = x + alpha * d;
    double fnew = fun(xnew, gnew);
    ++r.evaluations;
    double Delta = 2 * (fnew - fold) / (alpha * mu);  // comparison ratio
    // A step is taken only to a point whose value and gradient are finite: one non-finite
    // gradient would make every later direction NaN.
    if (std::isfinite(fnew) && Delta >= 0 && gnew.allFinite() && xnew.allFinite()) {
      success = true;
      ++nsuccess;
      double step = (alpha * d).cwiseAbs().maxCoeff();
      double fchange = std::abs(fnew - fold);
      x = xnew;
      fnow = fnew;
      gradold = grad;
      grad = gnew;
      if (step < o.x_tolerance || fchange < o.f_tolerance * std::max(1.0, std::abs(fnew))) {
        r.converged = true;
        break;
      }
      fold = fnew;
    } else {
      success = false;
    }
    if (!success || Delta < 0.25) lambda = std::min(4.0 * lambda, lambda_max);
    if (success && Delta > 0.75) lambda = std::max(0.5 * lambda, lambda_min);
    if (success) {
      if (nsuccess == n) {  // restart every n successful steps
        d = -grad;
        nsuccess = 0;
      } else {
        double beta = (gradold.dot(gradold) - grad.dot(gradold)) / mu;
        d = beta * d - grad;
      }
    }
  }
  r.iterations = std::min(r.iterations, o.max_iterations);
  r.f = fnow;
  return r;
}

OptimiseResult minimise_lbfgs(const Objective& fun, Eigen::VectorXd& x, const OptimiseOptions& o) {
  using dlib_vector = dlib::matrix<double, 0, 1>;
  OptimiseResult r;
  Eigen::VectorXd xe(x.size()), ge(x.size());
  // dlib asks for f and its gradient separately at the same point: evaluate once, cache.
  dlib_vector cached_x;
  double cached_f = 0;
  Eigen::VectorXd cached_g;
  // The best point evaluated whose value and gradient were finite: what is returned if dlib
  // ends at a point that is not (seen: a 20-frame state model of a sanitizer build ended at
  // NaN parameters). Anywhere else dlib's own end point stands.
  constexpr double kSubstitute = 1e100;
  Eigen::VectorXd best_x = x;
  double best_f = std::numeric_limits<double>::infinity();
  auto eval = [&](const dlib_vector& p) {
    if (cached_x.size() == p.size() && dlib::max(dlib::abs(cached_x - p)) == 0) return;
    for (Eigen::Index i = 0; i < xe.size(); ++i) xe[i] = p(i);
    cached_f = fun(xe, ge);
    // dlib rejects non-finite values; a huge value makes its line search back off instead
    if (!std::isfinite(cached_f) || !ge.allFinite() || !xe.allFinite()) {
      cached_f = kSubstitute;
      ge.setZero();
    } else if (cached_f < best_f) {
      best_f = cached_f;
      best_x = xe;
    }
    cached_g = ge;
    cached_x = p;
    ++r.evaluations;
  };
  auto f = [&](const dlib_vector& p) { eval(p); return cached_f; };
  auto g = [&](const dlib_vector& p) {
    eval(p);
    dlib_vector out(p.size());
    for (long i = 0; i < p.size(); ++i) out(i) = cached_g[i];
    return out;
  };
  dlib_vector p(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) p(i) = x[i];
  int iters = 0;
  double best = dlib::find_min(dlib::lbfgs_search_strategy(10), RelativeDeltaStop{o.f_tolerance, o.max_iterations, &iters}, f, g,
                               p, -std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = p(i);
  r.f = best;
  if (!x.allFinite() || !(best < kSubstitute)) {  // dlib ended where nothing was finite
    x = best_x;
    r.f = best_f;
  }
  r.iterations = std::max(0, iters - 1);
  r.converged = iters <= o.max_iterations;
  return r;
}

OptimiseResult minimise(Optimiser which, const Objective& f, Eigen::VectorXd& x, const OptimiseOptions& o) {
  return which == Optimiser::scg ? minimise_scg(f, x, o) : minimise_lbfgs(f, x, o);
}

}  // namespace talkhead::gp
