#include "eval/metrics.hpp"

#include <cmath>
#include <stdexcept>

namespace talkhead {
namespace {
void check(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.rows() == 0)
    throw std::invalid_argument("metrics: synthesis and ground truth differ in shape");
}
}  // namespace

double mse(const Eigen::MatrixXd& s, const Eigen::MatrixXd& t) {
  check(s, t);
  return (s - t).squaredNorm() / static_cast<double>(s.size());
}

double mean_correlation(const Eigen::MatrixXd& s, const Eigen::MatrixXd& t) {
  check(s, t);
  double sum = 0;
  for (Eigen::Index p = 0; p < s.cols(); ++p) {
    Eigen::VectorXd a = s.col(p).array() - s.col(p).mean();
    Eigen::VectorXd b = t.col(p).array() - t.col(p).mean();
    const double na = a.norm(), nb = b.norm();
    // Relative tests: a column of equal values has rounding-level spread, not correlation.
    const bool constant = na <= 1e-12 * (1 + s.col(p).cwiseAbs().maxCoeff()) * std::sqrt(s.rows()) ||
                          nb <= 1e-12 * (1 + t.col(p).cwiseAbs().maxCoeff()) * std::sqrt(t.rows());
    if (!constant) sum += a.dot(b) / (na * nb);
  }
  return sum / static_cast<double>(s.cols());
}

double normalised_mse(const Eigen::MatrixXd& s, const Eigen::MatrixXd& t) {
  check(s, t);
  double sum = 0;
  int used = 0;
  for (Eigen::Index p = 0; p < s.cols(); ++p) {
    const double var = (t.col(p).array() - t.col(p).mean()).square().mean();
    if (!(var > 0)) continue;
    sum += (s.col(p) - t.col(p)).squaredNorm() / static_cast<double>(s.rows()) / var;
    ++used;
  }
  return used ? sum / used : 0.0;
}

MethodSummary summarise(const std::string& name, const std::vector<SentenceScore>& scores) {
  MethodSummary m;
  m.name = name;
  m.sentences = scores.size();
  if (scores.empty()) return m;
  const double n = static_cast<double>(scores.size());
  for (const auto& s : scores) {
    m.amse += s.mse / n;
    m.acc += s.cc / n;
    m.nmse += s.nmse / n;
    m.lip_rmse_px += s.lip_rmse_px / n;
  }
  if (scores.size() > 1) {
    for (const auto& s : scores) {
      m.amse_sd += (s.mse - m.amse) * (s.mse - m.amse);
      m.acc_sd += (s.cc - m.acc) * (s.cc - m.acc);
    }
    m.amse_sd = std::sqrt(m.amse_sd / (n - 1));
    m.acc_sd = std::sqrt(m.acc_sd / (n - 1));
  }
  return m;
}

}  // namespace talkhead
