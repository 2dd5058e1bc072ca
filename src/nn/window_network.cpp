#include "nn/window_network.hpp"

#include <dlib/dnn.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <variant>

#include "core/log.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "nn/network_parts.hpp"

namespace talkhead::nn {
namespace {

// Hidden stacks of `D` fc-relu-(dropout | multiply) layers; fc sizes are set at run time.
// Inference replaces dropout by a multiply with its keep rate, as dlib intends.
template <int D, template <typename> class Drop>
struct Stack {
  using type = Drop<dlib::relu<dlib::fc<1, typename Stack<D - 1, Drop>::type>>>;
};
template <template <typename> class Drop>
struct Stack<0, Drop> {
  using type = dlib::input<dlib::matrix<float>>;
};
template <typename S>
using Dropout = dlib::dropout<S>;
template <typename S>
using Multiply = dlib::multiply<S>;
template <int D>
using TrainNet = dlib::loss_mean_squared_multioutput<dlib::fc<1, typename Stack<D, Dropout>::type>>;
template <int D>
using InferNet = dlib::loss_mean_squared_multioutput<dlib::fc<1, typename Stack<D, Multiply>::type>>;
using AnyInferNet = std::variant<InferNet<1>, InferNet<2>, InferNet<3>, InferNet<4>>;
constexpr int kMaxDepth = 4;

using Sample = dlib::matrix<float>;

// Sets the fc sizes (dlib visits from the output down) and the dropout rate.
template <typename Net>
void configure(Net& net, long outputs, long hidden, double dropout) {
  bool output_layer = true;
  dlib::visit_computational_layers(net, [&](auto& layer) {
    using L = std::decay_t<decltype(layer)>;
    if constexpr (std::is_same_v<L, dlib::fc_<1, dlib::FC_HAS_BIAS>>) {
      layer.set_num_outputs(output_layer ? outputs : hidden);
      output_layer = false;
    } else if constexpr (std::is_same_v<L, dlib::dropout_>) {
      layer = dlib::dropout_(static_cast<float>(dropout));
    }
  });
}

// Frame t's input window: rows t-K..t+K (clamped at the ends), flattened frame by frame.
Sample input_window(const Eigen::MatrixXd& x, Eigen::Index t, int K) {
  const Eigen::Index T = x.rows(), d = x.cols();
  Sample s((2 * K + 1) * d, 1);
  long k = 0;
  for (int j = -K; j <= K; ++j) {
    const Eigen::Index r = std::clamp<Eigen::Index>(t + j, 0, T - 1);
    for (Eigen::Index c = 0; c < d; ++c) s(k++) = static_cast<float>(x(r, c));
  }
  return s;
}

std::vector<Sample> input_windows(const Eigen::MatrixXd& x, int K) {
  std::vector<Sample> out;
  out.reserve(x.rows());
  for (Eigen::Index t = 0; t < x.rows(); ++t) out.push_back(input_window(x, t, K));
  return out;
}

// Adds output window `out` of frame t to the sums of the frames it covers (T frames, P
// values each, M frames each side): a frame's prediction is the mean of its windows.
void add_window(const Sample& out, Eigen::Index t, Eigen::Index P, int M, Eigen::MatrixXd& sum, Eigen::VectorXd& n) {
  for (int j = -M; j <= M; ++j) {
    const Eigen::Index u = t + j;
    if (u < 0 || u >= sum.rows()) continue;
    for (Eigen::Index c = 0; c < P; ++c) sum(u, c) += out((j + M) * P + c);
    n(u) += 1;
  }
}

std::uint64_t parameter_count(Eigen::Index inputs, Eigen::Index outputs, int hidden, int depth) {
  std::uint64_t n = 0, fan_in = inputs;
  for (int l = 0; l < depth; ++l) {
    n += (fan_in + 1) * hidden;
    fan_in = hidden;
  }
  return n + (fan_in + 1) * outputs;
}

}  // namespace

void WindowNetworkOptions::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("options", what);
  };
  need(input_context >= 0 && input_context <= 100, "the network's input context must be 0..100 frames");
  need(output_context >= 0 && output_context <= 50, "the network's output context must be 0..50 frames");
  need(hidden >= 1 && hidden <= 8192, "the network's hidden width must be 1..8192");
  need(depth >= 1 && depth <= kMaxDepth, "the network's depth must be 1..4 hidden layers");
  need(dropout >= 0 && dropout < 1, "the network's dropout rate must be in [0, 1)");
  need(learning_rate > 0 && learning_rate < 1, "the network's learning rate must be in (0, 1)");
  need(weight_decay >= 0, "the network's weight decay must be >= 0");
  need(batch >= 1 && max_epochs >= 1 && patience >= 1, "the network's batch, epochs and patience must be >= 1");
}

double WindowNetworkOptions::learning_rate_at(int epoch) const {
  if (schedule == LearningRateSchedule::constant) return learning_rate;
  // Epoch e trains at the rate of the curve's point (e - 1) / max_epochs: never quite zero.
  constexpr double kPi = 3.14159265358979323846;
  return learning_rate * 0.5 * (1 + std::cos(kPi * (epoch - 1) / max_epochs));
}

std::string schedule_name(LearningRateSchedule s) {
  return s == LearningRateSchedule::cosine ? "cosine" : "constant";
}

LearningRateSchedule parse_schedule(const std::string& name) {
  if (name == "constant") return LearningRateSchedule::constant;
  if (name == "cosine") return LearningRateSchedule::cosine;
  throw InputError("options", "the learning-rate schedule must be constant or cosine, not '" + name + "'");
}

namespace {

// Standardised predictions of a sentence by one network, a chunk of frames at a time: a long
// line's windows (2K+1 frames of inputs each) need not all exist at once. The
// chunks are whole batches, so the batches, and the numbers, are those of one pass.
template <typename Net>
Eigen::MatrixXd run(Net& net, const Eigen::MatrixXd& x, const WindowNetworkOptions& o, Eigen::Index P) {
  constexpr Eigen::Index kBatch = 256, kChunk = 8 * kBatch;
  const Eigen::Index T = x.rows();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(T, P);
  Eigen::VectorXd n = Eigen::VectorXd::Zero(T);
  std::vector<Sample> windows;
  for (Eigen::Index first = 0; first < T; first += kChunk) {
    const Eigen::Index last = std::min(T, first + kChunk);
    windows.clear();
    for (Eigen::Index t = first; t < last; ++t) windows.push_back(input_window(x, t, o.input_context));
    const auto outputs = net(windows, kBatch);
    for (Eigen::Index t = first; t < last; ++t) add_window(outputs[t - first], t, P, o.output_context, sum, n);
  }
  return sum.array().colwise() / n.array();
}

}  // namespace

struct WindowNetwork::Impl {
  WindowNetworkOptions options;
  Eigen::Index input_dims = 0, output_dims = 0;
  detail::TargetScale scale;
  AnyInferNet net;
  detail::NetworkPool<AnyInferNet> pool;

  Eigen::MatrixXd predict(const Eigen::MatrixXd& x) const {
    return scale.unstandardise(pool.with_copy(
        net, [&](AnyInferNet& copy) { return std::visit([&](auto& n) { return run(n, x, options, output_dims); }, copy); }));
  }
};

namespace {

// Frame samples of every sentence: input windows, and standardised target windows.
void samples_of(const WindowNetwork::Impl& impl, const std::vector<Eigen::MatrixXd>& inputs,
                const std::vector<Eigen::MatrixXd>& targets, std::vector<Sample>& X, std::vector<Sample>& Y) {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    for (auto& s : input_windows(inputs[i], impl.options.input_context)) X.push_back(std::move(s));
    for (auto& s : input_windows(impl.scale.standardise(targets[i]), impl.options.output_context)) Y.push_back(std::move(s));
  }
}

template <int D>
void train_depth(WindowNetwork::Impl& impl, const std::vector<Sample>& X, const std::vector<Sample>& Y,
                 const std::vector<Eigen::MatrixXd>& hx, const std::vector<Eigen::MatrixXd>& hz,
                 WindowTrainReport& report) {
  const auto& o = impl.options;
  // dlib seeds each layer's generator from std::rand (dropout at construction, fc weights at
  // the first forward pass): seeding it, and holding the lock until both have happened, makes
  // the network a function of the seed alone even when networks train side by side.
  std::unique_ptr<TrainNet<D>> holder;
  {
    std::lock_guard lock(detail::dlib_rand_mutex());
    std::srand(static_cast<unsigned>(o.seed));
    holder = std::make_unique<TrainNet<D>>();
    configure(*holder, static_cast<long>(Y[0].size()), o.hidden, o.dropout);
    (*holder)(X[0]);
  }
  TrainNet<D>& net = *holder;
  std::vector<dlib::adam> solvers(net.num_computational_layers,
                                  dlib::adam(static_cast<float>(o.weight_decay), 0.9f, 0.999f));
  std::mt19937_64 rng(o.seed);
  std::vector<std::size_t> order(X.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<Sample> bx, by;
  dlib::resizable_tensor x;
  detail::EarlyStopping early(o.patience, report);
  for (int epoch = 1; epoch <= o.max_epochs; ++epoch) {
    for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng() % (i + 1)]);
    const double rate = o.learning_rate_at(epoch);
    for (std::size_t b = 0; b < order.size(); b += o.batch) {
      const std::size_t e = std::min(order.size(), b + o.batch);
      bx.clear();
      by.clear();
      for (std::size_t k = b; k < e; ++k) {
        bx.push_back(X[order[k]]);
        by.push_back(Y[order[k]]);
      }
      net.to_tensor(bx.begin(), bx.end(), x);
      net.compute_parameter_gradients(x, by.begin());
      net.update_parameters(solvers, rate);
    }
    InferNet<D> candidate(net);
    const bool better = early.improved(epoch, hx, hz, [&](const Eigen::MatrixXd& input) {
      return impl.scale.unstandardise(run(candidate, input, o, impl.output_dims));
    });
    if (better)
      impl.net = std::move(candidate);
    else if (early.stop(epoch))
      break;
  }
}

// A network of the stored architecture, set up (parameters allocated) for `inputs` values.
template <int D>
AnyInferNet build_depth(const WindowNetworkOptions& o, Eigen::Index inputs, Eigen::Index outputs) {
  // dlib draws from std::rand as it builds layers: under the lock, a model read while another
  // network trains does not move that training's draws.
  std::lock_guard lock(detail::dlib_rand_mutex());
  TrainNet<D> train;
  configure(train, static_cast<long>(outputs * (2 * o.output_context + 1)), o.hidden, o.dropout);
  InferNet<D> net(train);
  net(Sample(dlib::zeros_matrix<float>((2 * o.input_context + 1) * inputs, 1)));
  return AnyInferNet(std::in_place_index<D - 1>, std::move(net));
}

}  // namespace

WindowNetwork::WindowNetwork() : impl_(std::make_unique<Impl>()) {}
WindowNetwork::~WindowNetwork() = default;
WindowNetwork::WindowNetwork(WindowNetwork&&) noexcept = default;
WindowNetwork& WindowNetwork::operator=(WindowNetwork&&) noexcept = default;

WindowNetwork WindowNetwork::train(const std::vector<Eigen::MatrixXd>& inputs,
                                   const std::vector<Eigen::MatrixXd>& targets,
                                   const std::vector<Eigen::MatrixXd>& heldout_inputs,
                                   const std::vector<Eigen::MatrixXd>& heldout_targets,
                                   const WindowNetworkOptions& options, WindowTrainReport* report) {
  options.validate();
  detail::check_training_sets(inputs, targets, heldout_inputs, heldout_targets);
  const auto t0 = std::chrono::steady_clock::now();
  // OpenBLAS rounds a product differently for another thread count: single-threaded BLAS
  // keeps the network independent of it (callers train several networks side by side).
  SerialBlas serial;
  WindowNetwork out;
  Impl& impl = *out.impl_;
  impl.options = options;
  impl.input_dims = inputs[0].cols();
  impl.output_dims = targets[0].cols();
  impl.scale = detail::TargetScale::of(targets);
  std::vector<Sample> X, Y;
  samples_of(impl, inputs, targets, X, Y);
  WindowTrainReport r;
  detail::with_depth<kMaxDepth>(options.depth, [&](auto d) {
    train_depth<decltype(d)::value>(impl, X, Y, heldout_inputs, heldout_targets, r);
  });
  if (r.best_epoch == 0) throw InputError("network training", "the held-out error was never finite");
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report) *report = r;
  return out;
}

Eigen::MatrixXd WindowNetwork::predict(const Eigen::MatrixXd& inputs) const {
  if (inputs.rows() == 0 || inputs.cols() != impl_->input_dims)
    throw InputError("network", "expects " + std::to_string(impl_->input_dims) + " inputs per frame, got " +
                                    std::to_string(inputs.cols()) + " for " + std::to_string(inputs.rows()) + " frames");
  SerialBlas serial;  // as in training: the same output whatever the BLAS thread count
  return impl_->predict(inputs);
}

Eigen::Index WindowNetwork::input_dims() const { return impl_->input_dims; }
Eigen::Index WindowNetwork::output_dims() const { return impl_->output_dims; }
const WindowNetworkOptions& WindowNetwork::options() const { return impl_->options; }

std::string WindowNetwork::settings() const {
  const auto& o = impl_->options;
  std::ostringstream s;
  s << "K=" << o.input_context << " M=" << o.output_context << " " << o.hidden << "x" << o.depth
    << " dropout=" << o.dropout;
  return s.str();
}

void WindowNetwork::write(BinaryWriter& w) const {
  const auto& o = impl_->options;
  w.put<std::int32_t>(o.input_context);
  w.put<std::int32_t>(o.output_context);
  w.put<std::int32_t>(o.hidden);
  w.put<std::int32_t>(o.depth);
  w.put<double>(o.dropout);
  w.put<std::uint64_t>(impl_->input_dims);
  w.put<std::uint64_t>(impl_->output_dims);
  impl_->scale.write(w);
  std::visit([&](const auto& net) { detail::write_parameters(net, w); }, impl_->net);
}

WindowNetwork WindowNetwork::read(BinaryReader& r) {
  WindowNetwork out;
  Impl& impl = *out.impl_;
  auto& o = impl.options;
  o.input_context = r.get<std::int32_t>();
  o.output_context = r.get<std::int32_t>();
  o.hidden = r.get<std::int32_t>();
  o.depth = r.get<std::int32_t>();
  o.dropout = r.real();
  try {
    o.validate();
  } catch (const InputError& e) {
    r.fail("has a bad network architecture (" + e.problem() + ")");
  }
  impl.input_dims = static_cast<Eigen::Index>(r.count(100000));
  impl.output_dims = static_cast<Eigen::Index>(r.count(100000));
  if (impl.input_dims < 1 || impl.output_dims < 1) r.fail("has a network without inputs or outputs");
  impl.scale = detail::TargetScale::read(r, impl.output_dims);
  // The parameters the architecture needs must be there before anything is allocated.
  const std::uint64_t in = impl.input_dims * (2 * o.input_context + 1);
  const std::uint64_t needed = parameter_count(in, impl.output_dims * (2 * o.output_context + 1), o.hidden, o.depth);
  if (needed > r.remaining() / sizeof(float)) r.fail("is truncated (network parameters)");
  impl.net = detail::with_depth<kMaxDepth>(
      o.depth, [&](auto d) { return build_depth<decltype(d)::value>(o, impl.input_dims, impl.output_dims); });
  std::visit([&](auto& net) { detail::read_parameters(net, r); }, impl.net);
  return out;
}

}  // namespace talkhead::nn
