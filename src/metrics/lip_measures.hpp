// Lip measures of 68-point landmark tracks, the measures of the lip-sync literature that do
// not depend on any face model: the inner-lip opening and mouth width followed over time,
// and the mouth landmark distance (LMD, Chen et al. 2019, ATVGnet).
//
// Contract: a track is one 68 x 2 matrix per frame in iBUG/dlib numbering (48-59 outer lip,
// 60-67 inner lip), pixel coordinates; only points 48-67 are read. Two tracks compared must
// have the same number of frames. Correlations are Pearson's r of the two series over the
// frames used, 0 when either series is constant (a still mouth follows nothing), NaN when
// fewer than 3 frames are used (the sentence then does not count in a mean).
#pragma once
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace talkhead {

using LipPoints = Eigen::Matrix<double, Eigen::Dynamic, 2>;  // 68 rows

// Mean of the inner-lip gaps 61-67, 62-66 and 63-65 (Euclidean, px).
double inner_lip_opening(const LipPoints& points);
// Distance between the mouth corners 48 and 54 (px).
double mouth_width(const LipPoints& points);
// The 20 mouth points 48-67 of each, their own mean removed, mean Euclidean distance (px).
double mouth_landmark_distance(const LipPoints& synthesis, const LipPoints& truth);

// Pearson's r of a and b over the entries where `use` is true (all when empty), with the
// contract's conventions for constant series and fewer than 3 entries.
double correlation_over(const std::vector<double>& a, const std::vector<double>& b, const std::vector<bool>& use = {});

struct LipScore {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  double opening_cc = kUnknown;         // over every frame used
  double opening_cc_speech = kUnknown;  // over speech frames used
  double width_cc = kUnknown;
  double lmd_px = kUnknown;             // mean over frames used
};

// A synthesis' track against the truth's. `use`: frames that count (e.g. frames where the
// truth's face was found; all when empty); `speech`: frames inside words (none when empty,
// and opening_cc_speech stays unknown). Both, when given, have the tracks' length.
LipScore compare_lips(const std::vector<LipPoints>& synthesis, const std::vector<LipPoints>& truth,
                      const std::vector<bool>& speech = {}, const std::vector<bool>& use = {});

}  // namespace talkhead
