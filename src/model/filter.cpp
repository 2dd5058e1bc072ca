#include "model/filter.hpp"

#include <cmath>
#include <numbers>
#include <vector>

namespace talkhead {
namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;
};

// Bilinear-transform Butterworth (Q = 1/sqrt 2), unit gain at DC.
Biquad butterworth(double cutoff, double rate) {
  const double k = std::tan(std::numbers::pi * cutoff / rate);
  const double q = std::numbers::sqrt2 / 2;
  const double norm = 1 / (1 + k / q + k * k);
  Biquad f;
  f.b0 = k * k * norm;
  f.b1 = 2 * f.b0;
  f.b2 = f.b0;
  f.a1 = 2 * (k * k - 1) * norm;
  f.a2 = (1 - k / q + k * k) * norm;
  return f;
}

// Runs the filter over v in place, starting from the steady state for v[0].
void run(const Biquad& f, std::vector<double>& v) {
  // Direct form II transposed, initial state for a constant input v[0].
  double s1 = v[0] * (1 - f.b0), s2 = v[0] * (f.b2 - f.a2);
  for (double& x : v) {
    const double y = f.b0 * x + s1;
    s1 = f.b1 * x - f.a1 * y + s2;
    s2 = f.b2 * x - f.a2 * y;
    x = y;
  }
}

}  // namespace

Eigen::MatrixXd zero_phase_lowpass(const Eigen::MatrixXd& x, double cutoff_hz, double rate_hz) {
  if (!(cutoff_hz > 0) || cutoff_hz >= rate_hz / 2 || x.rows() < 2) return x;
  const Biquad f = butterworth(cutoff_hz, rate_hz);
  const Eigen::Index n = x.rows();
  const Eigen::Index pad = std::min<Eigen::Index>(6, n - 1);
  Eigen::MatrixXd out(x.rows(), x.cols());
  std::vector<double> v(n + 2 * pad);
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    for (Eigen::Index i = 0; i < pad; ++i) {
      v[i] = 2 * x(0, c) - x(pad - i, c);
      v[n + pad + i] = 2 * x(n - 1, c) - x(n - 2 - i, c);
    }
    for (Eigen::Index i = 0; i < n; ++i) v[pad + i] = x(i, c);
    run(f, v);
    std::reverse(v.begin(), v.end());
    run(f, v);
    std::reverse(v.begin(), v.end());
    for (Eigen::Index i = 0; i < n; ++i) out(i, c) = v[pad + i];
  }
  return out;
}

}  // namespace talkhead
