// Zero-phase low-pass filtering of parameter trajectories (section 4.2.3's final smoothing).
//
// Contract: a second-order Butterworth low-pass run forwards then backwards over each column
// (so no delay), with the ends padded by odd reflection of 3 * order samples to avoid start-up
// transients. cutoff_hz <= 0 or >= the Nyquist rate leaves the data unchanged. Output has the
// input's shape.
#pragma once
#include <Eigen/Core>

namespace talkhead {

Eigen::MatrixXd zero_phase_lowpass(const Eigen::MatrixXd& x, double cutoff_hz, double sample_rate_hz);

}  // namespace talkhead
