// Lip measures against answers worked out by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "metrics/lip_measures.hpp"

using namespace talkhead;

namespace {

// A mouth whose inner lips are `open` px apart and whose corners are `width` px apart,
// centred at (cx, cy); the other 48 points stay at the origin (the measures ignore them).
LipPoints mouth(double open, double width, double cx = 100, double cy = 200) {
  LipPoints p = LipPoints::Zero(68, 2);
  for (int i = 48; i < 68; ++i) p.row(i) << cx, cy;
  p.row(48) << cx - width / 2, cy;
  p.row(54) << cx + width / 2, cy;
  for (int i : {61, 62, 63}) p(i, 1) = cy - open / 2;
  for (int i : {65, 66, 67}) p(i, 1) = cy + open / 2;
  return p;
}

}  // namespace

TEST(LipMeasures, OpeningAndWidthOfAKnownMouth) {
  const LipPoints p = mouth(6, 40);
  EXPECT_NEAR(inner_lip_opening(p), 6.0, 1e-12);
  EXPECT_NEAR(mouth_width(p), 40.0, 1e-12);
  // The gaps are Euclidean: a slanted pair counts its full length.
  LipPoints q = p;
  q(62, 0) += 3;
  q(62, 1) = 200 - 4;
  q(66, 1) = 200;  // gap 62-66: (3, 4) -> 5
  EXPECT_NEAR(inner_lip_opening(q), (6 + 5 + 6) / 3.0, 1e-12);
  EXPECT_THROW(inner_lip_opening(LipPoints::Zero(20, 2)), std::invalid_argument);
}

TEST(LipMeasures, MouthLandmarkDistanceIgnoresWhereTheMouthIs) {
  const LipPoints a = mouth(6, 40, 100, 200);
  EXPECT_NEAR(mouth_landmark_distance(a, mouth(6, 40, 130, 170)), 0.0, 1e-12);
  // Every mouth point 3 px to the right and point 48 20 px more: the shape's mean moves 4 px,
  // so after removing it point 48 is 19 px off and the other 19 points 1 px each.
  LipPoints b = a;
  b.col(0).segment(48, 20).array() += 3;
  b(48, 0) += 20;
  EXPECT_NEAR(mouth_landmark_distance(b, a), (19.0 + 19 * 1.0) / 20, 1e-12);
}

TEST(LipMeasures, CorrelationsOverFramesWithTheContractsConventions) {
  std::vector<LipPoints> truth, same, opposite, still;
  for (int k = 0; k < 10; ++k) {
    const double open = 2 + k % 5, width = 40 + k % 3;
    truth.push_back(mouth(open, width));
    same.push_back(mouth(2 * open, 2 * width, 90, 210));  // scaled and moved: r = 1, LMD > 0
    opposite.push_back(mouth(10 - open, 83 - width));
    still.push_back(mouth(4, 40));
  }
  const LipScore s = compare_lips(same, truth);
  EXPECT_NEAR(s.opening_cc, 1.0, 1e-12);
  EXPECT_NEAR(s.width_cc, 1.0, 1e-12);
  EXPECT_GT(s.lmd_px, 1.0);
  EXPECT_TRUE(std::isnan(s.opening_cc_speech));  // no speech frames given
  const LipScore o = compare_lips(opposite, truth);
  EXPECT_NEAR(o.opening_cc, -1.0, 1e-12);
  EXPECT_NEAR(o.width_cc, -1.0, 1e-12);
  EXPECT_EQ(compare_lips(still, truth).opening_cc, 0.0);  // a still mouth follows nothing
  EXPECT_NEAR(compare_lips(truth, truth).lmd_px, 0.0, 1e-12);

  // Speech frames: the synthesis agrees on frames 0-4 and opposes on 5-9.
  std::vector<LipPoints> half = same;
  for (int k = 5; k < 10; ++k) half[k] = opposite[k];
  std::vector<bool> first(10, false), last(10, false);
  for (int k = 0; k < 5; ++k) first[k] = last[k + 5] = true;
  EXPECT_NEAR(compare_lips(half, truth, first).opening_cc_speech, 1.0, 1e-12);
  EXPECT_NEAR(compare_lips(half, truth, last).opening_cc_speech, -1.0, 1e-12);
  // Frames not used (a face not found) count nowhere: speech frames 0-4 minus 0-2 leave two.
  std::vector<bool> use(10, true);
  use[0] = use[1] = use[2] = false;
  EXPECT_TRUE(std::isnan(compare_lips(half, truth, first, use).opening_cc_speech));
  EXPECT_NEAR(compare_lips(same, truth, {}, use).opening_cc, 1.0, 1e-12);
  EXPECT_THROW(compare_lips(same, std::vector<LipPoints>(truth.begin(), truth.begin() + 9)), std::invalid_argument);
}
