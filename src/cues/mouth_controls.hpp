// Continuous mouth controls from 2-D landmarks: what a rig or a blendshape face
// takes per frame, normalised over the speaker's own range.
//
// Measures are read in the face's own frame: distances over the jaw's width (points 0-16),
// "down" along the nose (27 -> 33), so pose and scale do not change them. Points use dlib's
// 68-point numbering; the subject's left is the image's right for a frontal face (points 54,
// 52, 56), as ARKit counts sides.
//
// What 2-D landmarks cannot give: lip protrusion (rounding is read as the narrowing of the
// mouth), the tongue, the teeth, cheek puff, and left/right differences beyond the corners'
// and lips' own positions.
//
// Contract: measure_mouth() requires every point of mouth_points() among `ids` and throws
// InputError("landmarks", ...) naming the first missing one; a MouthRange from fewer than two
// frames is an InputError; controls are in [0, 1].
#pragma once
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace talkhead {

// The raw measures, one column each (face-width units).
enum MouthMeasure {
  kLipOpening, kJawOpening, kMouthWidth, kLipRounding, kUpperLipRaise, kLowerLipDrop,
  kStretchLeft, kStretchRight, kSmileLeft, kSmileRight,
  kUpperUpLeft, kUpperUpRight, kLowerDownLeft, kLowerDownRight,
  kMouthMeasures
};
// The six controls of mouth.csv: the first six measures.
constexpr int kMouthControls = 6;
// Their names: lip_opening, jaw_opening, mouth_width, lip_rounding, upper_lip_raise, lower_lip_drop.
const std::array<const char*, kMouthControls>& mouth_control_names();

// The dlib numbers the measures read.
const std::vector<int>& mouth_points();

// Frames x kMouthMeasures from landmarks laid out as frames x (x0, y0, x1, y1, ...), where
// column pair i is point ids[i].
Eigen::MatrixXd measure_mouth(const Eigen::MatrixXd& landmarks, const std::vector<int>& ids);

// The speaker's range of each measure: its 2nd and 98th percentiles over reference frames,
// and its median (the rest of measures that depart from it only one way, like a smile).
struct MouthRange {
  Eigen::RowVectorXd low, median, high;
  static MouthRange of(const Eigen::MatrixXd& measures);
};

// Measures mapped to [0, 1]: (x - low) / (high - low), clamped.
Eigen::MatrixXd normalise_mouth(const Eigen::MatrixXd& measures, const MouthRange& range);

// ARKit blendshape names this maps to, in column order.
const std::vector<std::string>& arkit_names();
// Frames x arkit_names().size() in [0, 1] (docs/animation-tools.md has
// the mapping): jawOpen = jaw opening; mouthClose = jaw opening not matched by the lips;
// mouthFunnel / mouthPucker = rounding with / without an open mouth; stretch, smile, upper
// up, lower down per side from their measures, each counted from the speaker's median for
// stretch and smile (a neutral face gives 0) and from the low end for the others.
Eigen::MatrixXd arkit_weights(const Eigen::MatrixXd& measures, const MouthRange& range);

}  // namespace talkhead
