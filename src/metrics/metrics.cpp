#include "metrics/metrics.hpp"

#include <cmath>
#include <limits>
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
  return correlation_by_param(s, t).mean();
}

double mean_correlation_over(const Eigen::MatrixXd& s, const Eigen::MatrixXd& t, const std::vector<bool>& use) {
  check(s, t);
  if (use.size() != static_cast<std::size_t>(s.rows()))
    throw std::invalid_argument("metrics: frame selection of another length");
  std::vector<Eigen::Index> rows;
  for (std::size_t k = 0; k < use.size(); ++k)
    if (use[k]) rows.push_back(static_cast<Eigen::Index>(k));
  if (rows.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  return mean_correlation(s(rows, Eigen::all), t(rows, Eigen::all));
}

Eigen::VectorXd correlation_by_param(const Eigen::MatrixXd& s, const Eigen::MatrixXd& t) {
  check(s, t);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(s.cols());
  for (Eigen::Index p = 0; p < s.cols(); ++p) {
    Eigen::VectorXd a = s.col(p).array() - s.col(p).mean();
    Eigen::VectorXd b = t.col(p).array() - t.col(p).mean();
    const double na = a.norm(), nb = b.norm();
    // Relative tests: a column of equal values has rounding-level spread, not correlation.
    const bool constant = na <= 1e-12 * (1 + s.col(p).cwiseAbs().maxCoeff()) * std::sqrt(s.rows()) ||
                          nb <= 1e-12 * (1 + t.col(p).cwiseAbs().maxCoeff()) * std::sqrt(t.rows());
    if (!constant) r[p] = a.dot(b) / (na * nb);
  }
  return r;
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
  m.acc_by_param.assign(scores[0].cc_by_param.size(), 0.0);
  for (const auto& s : scores)
    for (std::size_t p = 0; p < m.acc_by_param.size() && p < static_cast<std::size_t>(s.cc_by_param.size()); ++p)
      m.acc_by_param[p] += s.cc_by_param[p] / n;
  // The mean of a measure over the sentences where it is defined.
  auto mean_defined = [&](auto get) {
    double sum = 0;
    int used = 0;
    for (const auto& s : scores)
      if (const double v = get(s); std::isfinite(v)) {
        sum += v;
        ++used;
      }
    return used ? sum / used : std::numeric_limits<double>::quiet_NaN();
  };
  m.acc_speech = mean_defined([](const SentenceScore& s) { return s.cc_speech; });
  m.acc_silence = mean_defined([](const SentenceScore& s) { return s.cc_silence; });
  m.lips.opening_cc = mean_defined([](const SentenceScore& s) { return s.lips.opening_cc; });
  m.lips.opening_cc_speech = mean_defined([](const SentenceScore& s) { return s.lips.opening_cc_speech; });
  m.lips.width_cc = mean_defined([](const SentenceScore& s) { return s.lips.width_cc; });
  m.lips.lmd_px = mean_defined([](const SentenceScore& s) { return s.lips.lmd_px; });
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
