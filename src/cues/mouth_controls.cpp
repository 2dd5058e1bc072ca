#include "cues/mouth_controls.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace talkhead {
namespace {

using Point = Eigen::Vector2d;

// One frame's points by dlib number.
class FramePoints {
 public:
  FramePoints(const Eigen::MatrixXd& landmarks, Eigen::Index row, const std::vector<int>& column_of)
      : landmarks_(landmarks), row_(row), column_of_(column_of) {}
  Point operator[](int id) const {
    const Eigen::Index c = column_of_[id];
    return {landmarks_(row_, 2 * c), landmarks_(row_, 2 * c + 1)};
  }

 private:
  const Eigen::MatrixXd& landmarks_;
  Eigen::Index row_;
  const std::vector<int>& column_of_;
};

Eigen::RowVectorXd measures_of(const FramePoints& p) {
  const double scale = std::max((p[16] - p[0]).norm(), 1e-9);
  Point down = p[33] - p[27];
  down /= std::max(down.norm(), 1e-9);
  const Point right(down.y(), -down.x());  // the image's right for an upright face
  auto along = [&](const Point& v) { return down.dot(v) / scale; };
  auto across = [&](const Point& v) { return right.dot(v) / scale; };
  const Point lip_centre = 0.5 * (p[51] + p[57]);
  Eigen::RowVectorXd m(kMouthMeasures);
  m[kLipOpening] = (along(p[67] - p[61]) + along(p[66] - p[62]) + along(p[65] - p[63])) / 3.0;
  m[kJawOpening] = along(p[8] - p[33]);
  m[kMouthWidth] = (p[54] - p[48]).norm() / scale;
  m[kLipRounding] = -m[kMouthWidth];             // narrowing: protrusion is not in 2-D
  m[kUpperLipRaise] = -along(p[51] - p[33]);      // the upper lip nearer the nose
  m[kLowerLipDrop] = -along(p[8] - p[57]);        // the lower lip nearer the chin
  m[kStretchLeft] = across(p[54] - p[33]);
  m[kStretchRight] = -across(p[48] - p[33]);
  m[kSmileLeft] = along(lip_centre - p[54]);      // the corner above the lips' centre
  m[kSmileRight] = along(lip_centre - p[48]);
  m[kUpperUpLeft] = -along(p[52] - p[33]);
  m[kUpperUpRight] = -along(p[50] - p[33]);
  m[kLowerDownLeft] = -along(p[8] - p[56]);
  m[kLowerDownRight] = -along(p[8] - p[58]);
  return m;
}

double percentile(std::vector<double> v, double q) {
  const std::size_t k = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double unit(double x, double from, double to) {
  return to - from > 1e-12 ? std::clamp((x - from) / (to - from), 0.0, 1.0) : 0.0;
}

}  // namespace

const std::array<const char*, kMouthControls>& mouth_control_names() {
  static const std::array<const char*, kMouthControls> names = {
      "lip_opening", "jaw_opening", "mouth_width", "lip_rounding", "upper_lip_raise", "lower_lip_drop"};
  return names;
}

const std::vector<int>& mouth_points() {
  static const std::vector<int> points = {0, 8, 16, 27, 33, 48, 50, 51, 52, 54, 56, 57, 58, 61, 62, 63, 65, 66, 67};
  return points;
}

Eigen::MatrixXd measure_mouth(const Eigen::MatrixXd& landmarks, const std::vector<int>& ids) {
  if (landmarks.cols() != 2 * static_cast<Eigen::Index>(ids.size()))
    throw InputError("landmarks", "two columns per point are needed");
  std::vector<int> column_of(68, -1);
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (ids[i] >= 0 && ids[i] < 68) column_of[ids[i]] = static_cast<int>(i);
  for (int id : mouth_points())
    if (column_of[id] < 0)
      throw InputError("landmarks", "point " + std::to_string(id) + " is missing (mouth controls need points 0, 8, 16, 27, 33 and 48-67)");
  Eigen::MatrixXd out(landmarks.rows(), kMouthMeasures);
  for (Eigen::Index k = 0; k < landmarks.rows(); ++k) out.row(k) = measures_of(FramePoints(landmarks, k, column_of));
  return out;
}

MouthRange MouthRange::of(const Eigen::MatrixXd& measures) {
  if (measures.rows() < 2 || measures.cols() != kMouthMeasures)
    throw InputError("mouth range", "needs at least two frames of every measure");
  MouthRange r;
  r.low.resize(kMouthMeasures);
  r.median.resize(kMouthMeasures);
  r.high.resize(kMouthMeasures);
  for (int j = 0; j < kMouthMeasures; ++j) {
    std::vector<double> v(measures.col(j).data(), measures.col(j).data() + measures.rows());
    r.low[j] = percentile(v, 0.02);
    r.median[j] = percentile(v, 0.5);
    r.high[j] = percentile(v, 0.98);
  }
  return r;
}

Eigen::MatrixXd normalise_mouth(const Eigen::MatrixXd& measures, const MouthRange& range) {
  Eigen::MatrixXd out(measures.rows(), measures.cols());
  for (Eigen::Index k = 0; k < measures.rows(); ++k)
    for (Eigen::Index j = 0; j < measures.cols(); ++j) out(k, j) = unit(measures(k, j), range.low[j], range.high[j]);
  return out;
}

const std::vector<std::string>& arkit_names() {
  static const std::vector<std::string> names = {
      "jawOpen",          "mouthClose",        "mouthFunnel",      "mouthPucker",
      "mouthStretchLeft", "mouthStretchRight", "mouthSmileLeft",   "mouthSmileRight",
      "mouthUpperUpLeft", "mouthUpperUpRight", "mouthLowerDownLeft", "mouthLowerDownRight"};
  return names;
}

Eigen::MatrixXd arkit_weights(const Eigen::MatrixXd& measures, const MouthRange& range) {
  const Eigen::MatrixXd n = normalise_mouth(measures, range);
  auto from_rest = [&](Eigen::Index k, int j) { return unit(measures(k, j), range.median[j], range.high[j]); };
  Eigen::MatrixXd w(measures.rows(), static_cast<Eigen::Index>(arkit_names().size()));
  for (Eigen::Index k = 0; k < measures.rows(); ++k) {
    const double lips = n(k, kLipOpening), jaw = n(k, kJawOpening), round = n(k, kLipRounding);
    w.row(k) << jaw, std::clamp(jaw - lips, 0.0, 1.0), round * lips, round * (1.0 - lips),
        from_rest(k, kStretchLeft), from_rest(k, kStretchRight), from_rest(k, kSmileLeft), from_rest(k, kSmileRight),
        n(k, kUpperUpLeft), n(k, kUpperUpRight), n(k, kLowerDownLeft), n(k, kLowerDownRight);
  }
  return w;
}

}  // namespace talkhead
