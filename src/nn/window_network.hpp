// A sliding-window network (Taylor et al., SIGGRAPH 2017): a fully connected network maps a
// window of per-frame inputs (frames t-K..t+K) to a window of per-frame outputs (t-M..t+M);
// a sentence's prediction for frame u is the mean of every window that covers u. Built on
// dlib's deep learning toolkit (CPU): ReLU layers with dropout, Adam, mini-batches, early
// stopping on held-out sentences.
//
// Contract: train() requires inputs[i].rows() == targets[i].rows() >= 1 for every sentence,
// equal widths (>= 1) across sentences, at least one sentence in each of the two sets, and a
// held-out error that is finite in some epoch; it throws InputError("options" | "network
// training", ...) otherwise. For one seed, training
// gives the same network whatever the number of OpenMP or OpenBLAS threads: it runs on one
// core with single-threaded BLAS (train several networks side by side to use more), and
// seeds std::rand, from which dlib draws initial weights and dropout masks, under a lock.
// A trained or read network is immutable; predict() is const and safe to call concurrently,
// and its output does not depend on the thread count either.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/binary.hpp"

namespace talkhead::nn {

// How the step size moves over the epochs: held (constant), or from the learning rate down to
// zero at max_epochs along half a cosine (cosine), which reaches a lower held-out error in
// fewer epochs than a held step.
enum class LearningRateSchedule { constant, cosine };

struct WindowNetworkOptions {
  int input_context = 12;   // K: input frames either side of the centre
  int output_context = 2;   // M: output frames either side; overlapping outputs are averaged
  int hidden = 512;         // units per hidden layer
  int depth = 3;            // hidden layers (1..4)
  double dropout = 0.5;     // dropout rate after every hidden layer
  double learning_rate = 1e-3;
  LearningRateSchedule schedule = LearningRateSchedule::constant;
  double weight_decay = 0;  // Adam's L2 weight decay
  int batch = 128;
  int max_epochs = 60;
  int patience = 8;         // epochs without a better held-out error before stopping
  std::uint64_t seed = 1;
  // Throws InputError("options", ...) for a value outside its range.
  void validate() const;
  // Adam's step size in epoch 1..max_epochs.
  double learning_rate_at(int epoch) const;
};

// "constant" or "cosine"; parse throws InputError("options", ...) for another name.
std::string schedule_name(LearningRateSchedule s);
LearningRateSchedule parse_schedule(const std::string& name);

struct WindowTrainReport {
  int epochs = 0, best_epoch = 0;
  double best_heldout_mse = 0;  // in target units, of the kept network
  double seconds = 0;
};

class WindowNetwork {
 public:
  WindowNetwork();
  ~WindowNetwork();
  WindowNetwork(WindowNetwork&&) noexcept;
  WindowNetwork& operator=(WindowNetwork&&) noexcept;

  // Trains on (inputs[i], targets[i]) sentence pairs, keeping the epoch with the lowest mean
  // squared error on the held-out pairs. Targets are standardised per column inside the
  // network; predict() returns them in their own units.
  static WindowNetwork train(const std::vector<Eigen::MatrixXd>& inputs, const std::vector<Eigen::MatrixXd>& targets,
                             const std::vector<Eigen::MatrixXd>& heldout_inputs,
                             const std::vector<Eigen::MatrixXd>& heldout_targets, const WindowNetworkOptions& options,
                             WindowTrainReport* report = nullptr);

  // frames x output_dims() for frames x input_dims() inputs (InputError("network", ...) for
  // another width or no frames).
  Eigen::MatrixXd predict(const Eigen::MatrixXd& inputs) const;

  Eigen::Index input_dims() const;
  Eigen::Index output_dims() const;
  const WindowNetworkOptions& options() const;
  // "K=12 M=2 512x3 dropout=0.5"
  std::string settings() const;

  void write(BinaryWriter& w) const;
  // Every size is checked against the bytes left and the architecture the header names, so a
  // damaged record fails with the reader's InputError, never a crash.
  static WindowNetwork read(BinaryReader& r);

  struct Impl;  // dlib's types stay out of this header

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace talkhead::nn
