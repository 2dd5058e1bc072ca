// The interface every synthesis method other than the SSGPDM implements (baselines.hpp lists
// them), what they learn from, and the per-frame inputs they share.
//
// Contract: predict() returns frames x visual-parameter features in the talking head's
// normalised units, for audio already normalised by the model. A Baseline is immutable after
// training and safe to share across threads.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/binary.hpp"

namespace talkhead {

// What a baseline learns from: per sentence, normalised audio, visual features, phones.
struct BaselineData {
  std::vector<Eigen::MatrixXd> audio, visual;
  std::vector<std::vector<std::string>> phones;
};

class Baseline {
 public:
  virtual ~Baseline() = default;
  virtual std::string name() const = 0;
  virtual Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones) const = 0;
  virtual void write(BinaryWriter& w) const = 0;
  // A short description of the chosen settings, e.g. "k=4 lambda=10".
  virtual std::string settings() const = 0;
  // Whether the baseline's sizes match a model of `audio_dims` coefficients and `params` visual
  // parameters (what predict() relies on; checked when a model file is loaded).
  virtual bool fits(Eigen::Index audio_dims, Eigen::Index params) const = 0;
  // How far predict()'s frame t looks: it depends only on the inputs of frames t-c..t+c (c the
  // value returned), so a long sentence can be predicted a piece at a time, each with c frames
  // of margin, and give the same frames. -1: on the whole sentence (a sequence model).
  virtual int context_frames() const { return -1; }
};

using BaselinePtr = std::shared_ptr<const Baseline>;

// The phones of the training sentences, sorted; index alphabet.size() is "unseen".
std::vector<std::string> phone_alphabet(const BaselineData& data);
// Per-frame inputs: the audio rows, or (one_hot) each frame's phone as a one-hot row over
// `alphabet` (sorted) plus a last column for a phone outside it.
Eigen::MatrixXd frame_inputs(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                             const std::vector<std::string>& alphabet, bool one_hot);

}  // namespace talkhead
