// How the convolutional network (conv_network.cpp) makes one training step of utterances of
// unequal lengths into samples of one length; inside src/nn (and its tests) only.
#pragma once
#include <dlib/matrix.h>

#include <cstdint>
#include <random>
#include <vector>

namespace talkhead::nn::detail {

using Sample = dlib::matrix<float>;  // values x frames (inputs) or channels x frames (targets)

// A step's utterances are cropped to at most this many frames.
constexpr long kMaxCrop = 400;

// Requires `members` non-empty, X[i].nc() == Y[i].nc() >= 1 for each, radius >= 0.
// X[i], Y[i] for i in `members`, each cropped at a random start to the shortest of them (at
// most kMaxCrop frames), into bx, by. A frame within `radius` of a cut the crop made sees
// zeros where the utterance has frames, so its target column is NaN (no target); a crop's
// end that is the utterance's own keeps its targets.
void crop_batch(const std::vector<Sample>& X, const std::vector<Sample>& Y, const std::vector<std::size_t>& members,
                int radius, std::mt19937_64& rng, std::vector<Sample>& bx, std::vector<Sample>& by);

}  // namespace talkhead::nn::detail
