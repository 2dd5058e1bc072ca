#include "metrics/lip_measures.hpp"

#include <cmath>
#include <stdexcept>

namespace talkhead {
namespace {

constexpr int kFirstMouthPoint = 48, kMouthPoints = 20;

void check_points(const LipPoints& p) {
  if (p.rows() != 68) throw std::invalid_argument("lip measures: a shape that is not 68 points");
}

double gap(const LipPoints& p, int i, int j) { return (p.row(i) - p.row(j)).norm(); }

}  // namespace

double inner_lip_opening(const LipPoints& p) {
  check_points(p);
  return (gap(p, 61, 67) + gap(p, 62, 66) + gap(p, 63, 65)) / 3;
}

double mouth_width(const LipPoints& p) {
  check_points(p);
  return gap(p, 48, 54);
}

double mouth_landmark_distance(const LipPoints& s, const LipPoints& t) {
  check_points(s);
  check_points(t);
  const LipPoints a = s.middleRows(kFirstMouthPoint, kMouthPoints);
  const LipPoints b = t.middleRows(kFirstMouthPoint, kMouthPoints);
  const LipPoints d = (a.rowwise() - a.colwise().mean()) - (b.rowwise() - b.colwise().mean());
  return d.rowwise().norm().mean();
}

double correlation_over(const std::vector<double>& a, const std::vector<double>& b, const std::vector<bool>& use) {
  if (a.size() != b.size() || (!use.empty() && use.size() != a.size()))
    throw std::invalid_argument("lip measures: series of different lengths");
  double n = 0, ma = 0, mb = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (use.empty() || use[k]) {
      ma += a[k];
      mb += b[k];
      ++n;
    }
  if (n < 3) return std::numeric_limits<double>::quiet_NaN();
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0, scale_a = 0, scale_b = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (use.empty() || use[k]) {
      sab += (a[k] - ma) * (b[k] - mb);
      saa += (a[k] - ma) * (a[k] - ma);
      sbb += (b[k] - mb) * (b[k] - mb);
      scale_a = std::max(scale_a, std::abs(a[k]));
      scale_b = std::max(scale_b, std::abs(b[k]));
    }
  // Relative tests, as metrics.hpp's: equal values have rounding-level spread, not correlation.
  const double root_n = std::sqrt(n);
  if (std::sqrt(saa) <= 1e-12 * (1 + scale_a) * root_n || std::sqrt(sbb) <= 1e-12 * (1 + scale_b) * root_n) return 0;
  return sab / std::sqrt(saa * sbb);
}

LipScore compare_lips(const std::vector<LipPoints>& synthesis, const std::vector<LipPoints>& truth,
                      const std::vector<bool>& speech, const std::vector<bool>& use) {
  const std::size_t n = truth.size();
  if (synthesis.size() != n || (!speech.empty() && speech.size() != n) || (!use.empty() && use.size() != n))
    throw std::invalid_argument("lip measures: tracks of different lengths");
  std::vector<double> open_s(n), open_t(n), width_s(n), width_t(n);
  double lmd = 0;
  std::size_t used = 0;
  for (std::size_t k = 0; k < n; ++k) {
    open_s[k] = inner_lip_opening(synthesis[k]);
    open_t[k] = inner_lip_opening(truth[k]);
    width_s[k] = mouth_width(synthesis[k]);
    width_t[k] = mouth_width(truth[k]);
    if (use.empty() || use[k]) {
      lmd += mouth_landmark_distance(synthesis[k], truth[k]);
      ++used;
    }
  }
  LipScore out;
  if (used > 0) out.lmd_px = lmd / static_cast<double>(used);
  out.opening_cc = correlation_over(open_s, open_t, use);
  out.width_cc = correlation_over(width_s, width_t, use);
  if (!speech.empty()) {
    std::vector<bool> in_speech(n);
    for (std::size_t k = 0; k < n; ++k) in_speech[k] = speech[k] && (use.empty() || use[k]);
    out.opening_cc_speech = correlation_over(open_s, open_t, in_speech);
  }
  return out;
}

}  // namespace talkhead
