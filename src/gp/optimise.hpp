// Gradient-based minimisers for the SGPDM objectives: small, interchangeable parts.
//
// An Objective returns f(x) and writes df/dx into `grad` (same size as x). Both minimisers
// start from `x`, overwrite it with the best point found and return a summary; neither throws
// on non-convergence (hitting max_iterations is reported, not an error).
#pragma once
#include <Eigen/Core>
#include <functional>
#include <string>

namespace talkhead::gp {

using Objective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& grad)>;

struct OptimiseOptions {
  int max_iterations = 200;
  double f_tolerance = 1e-6;  // stop when |f_k - f_{k+1}| < f_tolerance * max(1, |f|)
  double x_tolerance = 1e-8;  // SCG: stop when the step is below this (max norm)
};

struct OptimiseResult {
  double f = 0.0;
  int iterations = 0;
  int evaluations = 0;
  bool converged = false;
};

// Moller (1993) scaled conjugate gradient, as in Netlab's scg.m used by the GP-LVM toolboxes.
OptimiseResult minimise_scg(const Objective& f, Eigen::VectorXd& x, const OptimiseOptions& o);
// Limited-memory BFGS with dlib's line search (dlib::find_min, lbfgs_search_strategy(10)).
OptimiseResult minimise_lbfgs(const Objective& f, Eigen::VectorXd& x, const OptimiseOptions& o);

enum class Optimiser { scg, lbfgs };
OptimiseResult minimise(Optimiser which, const Objective& f, Eigen::VectorXd& x, const OptimiseOptions& o);

}  // namespace talkhead::gp
