// What the module's networks (window_network, conv_network) share, inside src/nn only: the
// lock on std::rand, the targets' standardisation, the training sets' checks, a pool of network copies for
// concurrent predictions, and a network's parameters in a model file.
//
// Contract: as each function says; a record's reader fails through BinaryReader (naming the
// file) on any size or value it does not expect, never a crash.
#pragma once
#include <dlib/dnn.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/binary.hpp"
#include "nn/window_network.hpp"

namespace talkhead::nn::detail {

// dlib draws initial weights and dropout masks from std::rand: every network seeds it and
// builds its layers under this one lock, so that networks training side by side are each a
// function of their own seed.
std::mutex& dlib_rand_mutex();

// Per-column standardisation of a network's targets: their mean and standard deviation over
// every frame (a constant column gets unit scale, so that it stays finite).
struct TargetScale {
  Eigen::RowVectorXd mean, sd;
  static TargetScale of(const std::vector<Eigen::MatrixXd>& targets);
  Eigen::MatrixXd standardise(const Eigen::MatrixXd& z) const;
  Eigen::MatrixXd unstandardise(const Eigen::MatrixXd& z) const;
  void write(BinaryWriter& w) const;
  // Fails unless both have `outputs` columns and every sd is > 0.
  static TargetScale read(BinaryReader& r, Eigen::Index outputs);
};

// InputError("network training", ...) unless both sets have sentences, each sentence's inputs
// and targets have the same frames (>= 1), and the widths (>= 1) agree within and across the
// sets.
void check_training_sets(const std::vector<Eigen::MatrixXd>& inputs, const std::vector<Eigen::MatrixXd>& targets,
                         const std::vector<Eigen::MatrixXd>& heldout_inputs,
                         const std::vector<Eigen::MatrixXd>& heldout_targets);

// Early stopping: after each epoch, the held-out mean squared error of its network (each
// held-out sentence predicted in target units by `predict`); improved() says whether to keep
// that network, stop() whether `patience` epochs have passed without a better one. The
// report gets the epochs and the best epoch and error.
class EarlyStopping {
 public:
  EarlyStopping(int patience, WindowTrainReport& report) : patience_(patience), report_(report) {}
  template <typename Predict>
  bool improved(int epoch, const std::vector<Eigen::MatrixXd>& heldout_inputs,
                const std::vector<Eigen::MatrixXd>& heldout_targets, Predict&& predict) {
    double sq = 0, n = 0;
    for (std::size_t i = 0; i < heldout_inputs.size(); ++i) {
      const Eigen::MatrixXd p = predict(heldout_inputs[i]);
      sq += (p - heldout_targets[i]).squaredNorm();
      n += static_cast<double>(p.size());
    }
    return record(epoch, sq / n);
  }
  bool stop(int epoch) const { return epoch - report_.best_epoch >= patience_; }

 private:
  bool record(int epoch, double mse);
  int patience_;
  WindowTrainReport& report_;
  double best_ = std::numeric_limits<double>::infinity();
};

// f(std::integral_constant<int, D>{}) for the compile-time depth D in 1..Max that is `depth`
// (a network's type fixes its depth); a validated depth is in range, one beyond it gets Max.
template <int Max, int D = 1, typename F>
auto with_depth(int depth, F&& f) {
  if constexpr (D < Max)
    if (depth != D) return with_depth<Max, D + 1>(depth, std::forward<F>(f));
  return f(std::integral_constant<int, D>{});
}

// dlib's forward pass writes into the network's layers: each concurrent prediction takes a
// copy of the network from the pool (made on demand) and gives it back.
template <typename Net>
class NetworkPool {
 public:
  template <typename F>
  auto with_copy(const Net& network, F&& f) const {
    std::unique_ptr<Net> local;
    {
      std::lock_guard lock(mutex_);
      if (!pool_.empty()) {
        local = std::move(pool_.back());
        pool_.pop_back();
      }
    }
    if (!local) local = std::make_unique<Net>(network);
    auto result = f(*local);
    std::lock_guard lock(mutex_);
    pool_.push_back(std::move(local));
    return result;
  }

 private:
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<Net>> pool_;
};

// Every parameter tensor of a dlib network, in dlib's order: its size, then its floats.
template <typename Net>
void write_parameters(Net copy, BinaryWriter& w) {
  dlib::visit_layer_parameters(copy, [&](dlib::tensor& t) {
    w.put<std::uint64_t>(t.size());
    w.put_bytes(std::string_view(reinterpret_cast<const char*>(t.host()), t.size() * sizeof(float)));
  });
}

// Fills a network of the recorded architecture (its tensors allocated) from such a record.
template <typename Net>
void read_parameters(Net& net, BinaryReader& r) {
  dlib::visit_layer_parameters(net, [&](dlib::tensor& t) {
    if (r.get<std::uint64_t>() != t.size()) r.fail("has network parameters of the wrong size");
    float* p = t.host();
    for (std::size_t k = 0; k < t.size(); ++k) {
      p[k] = r.get<float>();
      if (!std::isfinite(p[k])) r.fail("holds a non-finite network parameter");
    }
  });
}

}  // namespace talkhead::nn::detail
