// Baseline synthesis methods trained on the same data as the SSGPDM (issue 8):
//   mean-face          the training mean of the visual features, every frame;
//   window-regression  ridge regression from +-k MFCC frames to the visual features;
//   phone-regression   the same from +-k one-hot phone labels;
//   voice-puppetry     Brand's HMM (voice_puppetry.hpp);
//   dnn-window, dnn-window-audio  sliding-window networks (window_networks.hpp).
//   dnn-stream                     the causal network for live audio (stream_network.hpp);
//   sgpdm-sparse       one whole-corpus SGPDM with inducing points (sparse_sgpdm.hpp).
// Window half-width k and ridge penalty are chosen on validation sentences (the lowest MSE
// over a grid), then the regression is refitted on all training sentences.
//
// Contract: predict() returns frames x visual-parameter features in the talking head's
// normalised units, for audio already normalised by the model. Baselines are immutable after
// training and safe to share across threads.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "methods/baseline.hpp"
#include "methods/sparse_sgpdm.hpp"
#include "nn/window_network.hpp"

namespace talkhead {

struct BaselineOptions {
  bool networks = true;                    // train dnn-window and dnn-window-audio
  nn::WindowNetworkOptions phone_network;  // dnn-window
  // dnn-window also sees the MFCC window: validation ACC 0.542 against 0.511 for phones alone
  // (README, "Sliding-window networks").
  bool phone_network_audio = true;
  nn::WindowNetworkOptions audio_network;  // dnn-window-audio
  // dnn-stream (stream_network.hpp): the MFCC of 2K - lookahead past frames and `stream_lookahead` coming
  // ones, one output frame per window; smaller than the others, it is the live method.
  bool stream_network_on = true;
  nn::WindowNetworkOptions stream_network = [] {
    nn::WindowNetworkOptions o;
    o.input_context = 8;
    o.output_context = 0;
    o.hidden = 256;
    o.depth = 2;
    return o;
  }();
  int stream_lookahead = 3;                // frames (120 ms)
  // sgpdm-sparse: off by default (it loses on validation, README "Why the SSGPDM loses", and
  // stores its training data: +37 MB on GRID's 250 sentences).
  bool sparse_sgpdm_on = false;
  SparseSgpdmOptions sparse_sgpdm;
  void validate() const;
};

// Trains every baseline; `validation` picks the settings (may be empty: defaults are kept,
// and the networks stop early on the last tenth of the training sentences instead).
// `seconds`, if given, receives each baseline's training time (validation search included).
std::vector<BaselinePtr> train_baselines(const BaselineData& train, const BaselineData& validation,
                                         const BaselineOptions& options = {},
                                         std::vector<std::pair<std::string, double>>* seconds = nullptr);
BaselinePtr read_baseline(BinaryReader& r);

// Ridge regression with an unpenalised intercept: W minimising |[1 X] W - Z|^2 + lambda |W_x|^2.
Eigen::MatrixXd ridge(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Z, double lambda);

}  // namespace talkhead
