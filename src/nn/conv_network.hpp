// A temporal convolutional network: per-frame outputs from a stack of 1-D convolutions over
// the whole utterance, the same weights at every frame. The first layer spans every input
// value of `first_kernel` frames; each further layer convolves `kernel` frames of the layer
// below; a 1x1 convolution gives the outputs. Frame t's output depends on the inputs of
// frames t-R..t+R, R = receptive_radius(). Built on dlib's deep learning toolkit (CPU): ReLU,
// dropout, Adam, whole utterances as samples, early stopping on held-out utterances.
//
// Contract: train() requires inputs[i].rows() == targets[i].rows() >= 1 for every utterance,
// equal widths (>= 1) across utterances and at least one utterance in each set, and a
// held-out error that is finite in some epoch; InputError
// ("options" | "network training", ...) otherwise. For one seed it gives the same network
// whatever the number of OpenMP or OpenBLAS threads (one core, single-threaded BLAS, std::rand
// seeded under the window networks' lock). A trained or read network is immutable; predict()
// is const and safe to call concurrently.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/binary.hpp"
#include "nn/window_network.hpp"

namespace talkhead::nn {

// Defaults: the best of the settings tried on validation (docs/methods.md, "A temporal
// convolutional network").
struct ConvNetworkOptions {
  int channels = 256;     // filters of every hidden layer
  int depth = 4;          // hidden convolution layers (1..6), the first over every input
  double dropout = 0.5;   // after every hidden layer
  double learning_rate = 1e-3;
  int batch = 4;          // utterances per step
  int max_epochs = 120;
  int patience = 10;
  std::uint64_t seed = 1;
  void validate() const;  // InputError("options", ...) outside the ranges
};

// Kernel widths (frames) of the first and of every further hidden layer (a first layer of 25
// frames, the window networks' span, did worse on validation).
constexpr int kConvFirstKernel = 9;
constexpr int kConvKernel = 9;
// Frames either side that a frame's output depends on.
int receptive_radius(int depth);

class ConvNetwork {
 public:
  ConvNetwork();
  ~ConvNetwork();
  ConvNetwork(ConvNetwork&&) noexcept;
  ConvNetwork& operator=(ConvNetwork&&) noexcept;

  // Keeps the epoch with the lowest held-out mean squared error; targets are standardised
  // per column inside the network and predict() returns them in their own units.
  static ConvNetwork train(const std::vector<Eigen::MatrixXd>& inputs, const std::vector<Eigen::MatrixXd>& targets,
                           const std::vector<Eigen::MatrixXd>& heldout_inputs,
                           const std::vector<Eigen::MatrixXd>& heldout_targets, const ConvNetworkOptions& options,
                           WindowTrainReport* report = nullptr);

  // frames x output_dims() for frames x input_dims() inputs (InputError("network", ...) for
  // another width or no frames).
  Eigen::MatrixXd predict(const Eigen::MatrixXd& inputs) const;

  Eigen::Index input_dims() const;
  Eigen::Index output_dims() const;
  const ConvNetworkOptions& options() const;
  std::string settings() const;  // "conv 256x4 k=9,9 dropout=0.5"

  void write(BinaryWriter& w) const;
  // Sizes are checked against the bytes left and the architecture, as WindowNetwork::read.
  // The record holds the architecture (channels, depth, kernels, dropout), not the training
  // schedule: a read network's options() have the default learning rate, batch, epochs,
  // patience and seed.
  static ConvNetwork read(BinaryReader& r);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace talkhead::nn
