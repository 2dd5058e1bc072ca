// Per-frame phonetic context as model input: the one-hot visemes (phones.hpp's 13 classes) of
// frames t + offset, for a window of offsets around each frame t.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace talkhead {

// Offsets -half_width, -half_width + step, ..., <= half_width; empty when half_width is 0.
std::vector<int> context_offsets(int half_width, int step);

// Row t: for each offset j, 13 columns with a 1 at the viseme of frame t + offsets[j] (frames
// clamped to the sentence). Labels that are not phones (SIL, noise, unknown) count as silence.
Eigen::MatrixXd viseme_context(const std::vector<std::string>& phones, const std::vector<int>& offsets);

}  // namespace talkhead
