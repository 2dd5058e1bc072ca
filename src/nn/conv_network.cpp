#include "nn/conv_network.hpp"

#include <dlib/dnn.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <variant>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/parallel.hpp"
#include "nn/conv_crop.hpp"
#include "nn/network_parts.hpp"

namespace talkhead::nn {
namespace {

// Mean over frames of the squared error summed over the channels, for a network whose output
// is one row of frames (k channels x 1 x frames). A target column of NaN is a frame without
// a target (near a cut a crop made): it adds nothing, and its gradient is zero.
class loss_frame_mse_ {
 public:
  typedef dlib::matrix<float> training_label_type;  // channels x frames
  typedef dlib::matrix<float> output_label_type;

  template <typename SUB_TYPE, typename label_iterator>
  void to_label(const dlib::tensor&, const SUB_TYPE& sub, label_iterator iter) const {
    const dlib::tensor& out = sub.get_output();
    const float* p = out.host();
    const long K = out.k(), C = out.nc();
    for (long i = 0; i < out.num_samples(); ++i, ++iter) {
      iter->set_size(K, C);
      for (long k = 0; k < K; ++k)
        for (long c = 0; c < C; ++c) (*iter)(k, c) = p[(i * K + k) * C + c];
    }
  }

  template <typename const_label_iterator, typename SUBNET>
  double compute_loss_value_and_gradient(const dlib::tensor&, const_label_iterator truth, SUBNET& sub) const {
    const dlib::tensor& out = sub.get_output();
    dlib::tensor& grad = sub.get_gradient_input();
    const long N = out.num_samples(), K = out.k(), C = out.nc();
    double frames = 0;
    for (long i = 0; i < N; ++i)
      for (long c = 0; c < C; ++c) frames += std::isnan(truth[i](0, c)) ? 0 : 1;
    const double scale = frames > 0 ? 1.0 / frames : 0;
    const float* o = out.host();
    float* g = grad.host();
    double loss = 0;
    for (long i = 0; i < N; ++i)
      for (long k = 0; k < K; ++k)
        for (long c = 0; c < C; ++c) {
          const long at = (i * K + k) * C + c;
          const float y = truth[i](k, c);
          if (std::isnan(y)) {
            g[at] = 0;
            continue;
          }
          const double d = o[at] - y;
          loss += scale * d * d;
          g[at] = static_cast<float>(2 * scale * d);
        }
    return loss;
  }
  // No dlib serialize, printing or XML: the network's parameters go into talkhead's own
  // records (network_parts.hpp), and nothing prints it.
};

// Filter counts are set at run time (configure); the template's 1 is a placeholder.
template <typename S>
using FirstConv = dlib::add_layer<dlib::con_<1, 0, kConvFirstKernel, 1, 1, 0, kConvFirstKernel / 2>, S>;
template <typename S>
using HiddenConv = dlib::add_layer<dlib::con_<1, 1, kConvKernel, 1, 1, 0, kConvKernel / 2>, S>;
template <typename S>
using OutputConv = dlib::add_layer<dlib::con_<1, 1, 1, 1, 1, 0, 0>, S>;

template <int D, template <typename> class Drop>
struct ConvStack {
  using type = Drop<dlib::relu<HiddenConv<typename ConvStack<D - 1, Drop>::type>>>;
};
template <template <typename> class Drop>
struct ConvStack<1, Drop> {
  using type = Drop<dlib::relu<FirstConv<dlib::input<dlib::matrix<float>>>>>;
};
template <typename S>
using Dropout = dlib::dropout<S>;
template <typename S>
using Multiply = dlib::multiply<S>;
template <int D>
using TrainNet = dlib::add_loss_layer<loss_frame_mse_, OutputConv<typename ConvStack<D, Dropout>::type>>;
template <int D>
using InferNet = dlib::add_loss_layer<loss_frame_mse_, OutputConv<typename ConvStack<D, Multiply>::type>>;
using AnyInferNet = std::variant<InferNet<1>, InferNet<2>, InferNet<3>, InferNet<4>, InferNet<5>, InferNet<6>>;
constexpr int kMaxDepth = 6;

using detail::Sample;

template <typename L>
struct IsConv : std::false_type {};
template <long a, long b, long c, int d, int e, int f, int g>
struct IsConv<dlib::con_<a, b, c, d, e, f, g>> : std::true_type {};

// Sets the filter counts (dlib visits from the output down) and the dropout rate.
template <typename Net>
void configure(Net& net, long outputs, long channels, double dropout) {
  bool output_layer = true;
  dlib::visit_computational_layers(net, [&](auto& layer) {
    using L = std::decay_t<decltype(layer)>;
    if constexpr (IsConv<L>::value) {
      layer.set_num_filters(output_layer ? outputs : channels);
      output_layer = false;
    } else if constexpr (std::is_same_v<L, dlib::dropout_>) {
      layer = dlib::dropout_(static_cast<float>(dropout));
    }
  });
}

Sample transposed(const Eigen::MatrixXd& x) {
  Sample s(x.cols(), x.rows());
  for (Eigen::Index t = 0; t < x.rows(); ++t)
    for (Eigen::Index c = 0; c < x.cols(); ++c) s(c, t) = static_cast<float>(x(t, c));
  return s;
}

template <typename Net>
Eigen::MatrixXd run(Net& net, const Eigen::MatrixXd& x) {
  const Sample out = net(transposed(x));
  Eigen::MatrixXd z(out.nc(), out.nr());
  for (long c = 0; c < out.nc(); ++c)
    for (long k = 0; k < out.nr(); ++k) z(c, k) = out(k, c);
  return z;
}

std::uint64_t parameter_count(Eigen::Index inputs, Eigen::Index outputs, int channels, int depth) {
  std::uint64_t n = static_cast<std::uint64_t>(channels) * (inputs * kConvFirstKernel + 1);
  n += static_cast<std::uint64_t>(depth - 1) * channels * (static_cast<std::uint64_t>(channels) * kConvKernel + 1);
  return n + static_cast<std::uint64_t>(outputs) * (channels + 1);
}

}  // namespace

namespace detail {

void crop_batch(const std::vector<Sample>& X, const std::vector<Sample>& Y, const std::vector<std::size_t>& members,
                int radius, std::mt19937_64& rng, std::vector<Sample>& bx, std::vector<Sample>& by) {
  long L = kMaxCrop;
  for (std::size_t i : members) L = std::min(L, X[i].nc());
  bx.clear();
  by.clear();
  for (std::size_t i : members) {
    const long T = X[i].nc();
    const long first = T > L ? static_cast<long>(rng() % static_cast<std::uint64_t>(T - L + 1)) : 0;
    bx.push_back(dlib::colm(X[i], dlib::range(first, first + L - 1)));
    Sample y = dlib::colm(Y[i], dlib::range(first, first + L - 1));
    for (long c = 0; c < L; ++c)
      if ((first > 0 && c < radius) || (first + L < T && c >= L - radius))
        dlib::set_colm(y, c) = std::numeric_limits<float>::quiet_NaN();
    by.push_back(std::move(y));
  }
}

}  // namespace detail

int receptive_radius(int depth) { return kConvFirstKernel / 2 + (depth - 1) * (kConvKernel / 2); }

void ConvNetworkOptions::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("options", what);
  };
  need(channels >= 1 && channels <= 4096, "the convolutional network's channels must be 1..4096");
  need(depth >= 1 && depth <= kMaxDepth, "the convolutional network's depth must be 1..6 layers");
  need(dropout >= 0 && dropout < 1, "the convolutional network's dropout rate must be in [0, 1)");
  need(learning_rate > 0 && learning_rate < 1, "the convolutional network's learning rate must be in (0, 1)");
  need(batch >= 1 && max_epochs >= 1 && patience >= 1,
       "the convolutional network's batch, epochs and patience must be >= 1");
}

struct ConvNetwork::Impl {
  ConvNetworkOptions options;
  Eigen::Index input_dims = 0, output_dims = 0;
  detail::TargetScale scale;
  AnyInferNet net;
  detail::NetworkPool<AnyInferNet> pool;

  Eigen::MatrixXd predict(const Eigen::MatrixXd& x) const {
    return scale.unstandardise(
        pool.with_copy(net, [&](AnyInferNet& copy) { return std::visit([&](auto& n) { return run(n, x); }, copy); }));
  }
};

namespace {

template <int D>
void train_depth(ConvNetwork::Impl& impl, const std::vector<Sample>& X, const std::vector<Sample>& Y,
                 const std::vector<Eigen::MatrixXd>& hx, const std::vector<Eigen::MatrixXd>& hz,
                 WindowTrainReport& report) {
  const auto& o = impl.options;
  std::unique_ptr<TrainNet<D>> holder;
  {
    std::lock_guard lock(detail::dlib_rand_mutex());
    std::srand(static_cast<unsigned>(o.seed));
    holder = std::make_unique<TrainNet<D>>();
    configure(*holder, static_cast<long>(impl.output_dims), o.channels, o.dropout);
    (*holder)(X[0]);
  }
  TrainNet<D>& net = *holder;
  std::vector<dlib::adam> solvers(net.num_computational_layers, dlib::adam(0.0f, 0.9f, 0.999f));
  std::mt19937_64 rng(o.seed);
  const int radius = receptive_radius(D);
  std::vector<std::size_t> order(X.size());
  std::vector<Sample> bx, by;
  dlib::resizable_tensor x;
  detail::EarlyStopping early(o.patience, report);
  for (int epoch = 1; epoch <= o.max_epochs; ++epoch) {
    // Shuffled, then grouped by length (ties stay shuffled), so that a step's crops lose little.
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng() % (i + 1)]);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return X[a].nc() < X[b].nc(); });
    std::vector<std::vector<std::size_t>> batches;
    for (std::size_t b = 0; b < order.size(); b += o.batch)
      batches.emplace_back(order.begin() + b, order.begin() + std::min(order.size(), b + o.batch));
    for (std::size_t i = batches.size() - 1; i > 0; --i) std::swap(batches[i], batches[rng() % (i + 1)]);
    for (const auto& members : batches) {
      detail::crop_batch(X, Y, members, radius, rng, bx, by);
      net.to_tensor(bx.begin(), bx.end(), x);
      net.compute_parameter_gradients(x, by.begin());
      net.update_parameters(solvers, o.learning_rate);
    }
    InferNet<D> candidate(net);
    const bool better = early.improved(epoch, hx, hz, [&](const Eigen::MatrixXd& input) {
      return impl.scale.unstandardise(run(candidate, input));
    });
    if (better)
      impl.net = AnyInferNet(std::in_place_index<D - 1>, std::move(candidate));
    else if (early.stop(epoch))
      break;
  }
}

template <int D>
AnyInferNet build_depth(const ConvNetworkOptions& o, Eigen::Index inputs, Eigen::Index outputs) {
  // dlib draws from std::rand as it builds layers: under the lock, a model read while another
  // network trains does not move that training's draws.
  std::lock_guard lock(detail::dlib_rand_mutex());
  TrainNet<D> train;
  configure(train, static_cast<long>(outputs), o.channels, o.dropout);
  InferNet<D> net(train);
  net(Sample(dlib::zeros_matrix<float>(inputs, kConvFirstKernel)));
  return AnyInferNet(std::in_place_index<D - 1>, std::move(net));
}

}  // namespace

ConvNetwork::ConvNetwork() : impl_(std::make_unique<Impl>()) {}
ConvNetwork::~ConvNetwork() = default;
ConvNetwork::ConvNetwork(ConvNetwork&&) noexcept = default;
ConvNetwork& ConvNetwork::operator=(ConvNetwork&&) noexcept = default;

ConvNetwork ConvNetwork::train(const std::vector<Eigen::MatrixXd>& inputs, const std::vector<Eigen::MatrixXd>& targets,
                               const std::vector<Eigen::MatrixXd>& heldout_inputs,
                               const std::vector<Eigen::MatrixXd>& heldout_targets, const ConvNetworkOptions& options,
                               WindowTrainReport* report) {
  options.validate();
  detail::check_training_sets(inputs, targets, heldout_inputs, heldout_targets);
  const auto t0 = std::chrono::steady_clock::now();
  SerialBlas serial;  // the same network whatever the BLAS thread count
  ConvNetwork out;
  Impl& impl = *out.impl_;
  impl.options = options;
  impl.input_dims = inputs[0].cols();
  impl.output_dims = targets[0].cols();
  impl.scale = detail::TargetScale::of(targets);
  std::vector<Sample> X, Y;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    X.push_back(transposed(inputs[i]));
    Y.push_back(transposed(impl.scale.standardise(targets[i])));
  }
  WindowTrainReport r;
  detail::with_depth<kMaxDepth>(options.depth, [&](auto d) {
    train_depth<decltype(d)::value>(impl, X, Y, heldout_inputs, heldout_targets, r);
  });
  if (r.best_epoch == 0) throw InputError("network training", "the held-out error was never finite");
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report) *report = r;
  return out;
}

Eigen::MatrixXd ConvNetwork::predict(const Eigen::MatrixXd& inputs) const {
  if (inputs.rows() == 0 || inputs.cols() != impl_->input_dims)
    throw InputError("network", "expects " + std::to_string(impl_->input_dims) + " inputs per frame, got " +
                                    std::to_string(inputs.cols()) + " for " + std::to_string(inputs.rows()) + " frames");
  SerialBlas serial;
  return impl_->predict(inputs);
}

Eigen::Index ConvNetwork::input_dims() const { return impl_->input_dims; }
Eigen::Index ConvNetwork::output_dims() const { return impl_->output_dims; }
const ConvNetworkOptions& ConvNetwork::options() const { return impl_->options; }

std::string ConvNetwork::settings() const {
  const auto& o = impl_->options;
  std::ostringstream s;
  s << "conv " << o.channels << "x" << o.depth << " k=" << kConvFirstKernel << "," << kConvKernel
    << " dropout=" << o.dropout;
  return s.str();
}

void ConvNetwork::write(BinaryWriter& w) const {
  const auto& o = impl_->options;
  w.put<std::int32_t>(o.channels);
  w.put<std::int32_t>(o.depth);
  w.put<std::int32_t>(kConvFirstKernel);
  w.put<std::int32_t>(kConvKernel);
  w.put<double>(o.dropout);
  w.put<std::uint64_t>(impl_->input_dims);
  w.put<std::uint64_t>(impl_->output_dims);
  impl_->scale.write(w);
  std::visit([&](const auto& net) { detail::write_parameters(net, w); }, impl_->net);
}

ConvNetwork ConvNetwork::read(BinaryReader& r) {
  ConvNetwork out;
  Impl& impl = *out.impl_;
  auto& o = impl.options;
  o.channels = r.get<std::int32_t>();
  o.depth = r.get<std::int32_t>();
  const auto first_kernel = r.get<std::int32_t>(), kernel = r.get<std::int32_t>();
  o.dropout = r.real();
  try {
    o.validate();
  } catch (const InputError& e) {
    r.fail("has a bad network architecture (" + e.problem() + ")");
  }
  if (first_kernel != kConvFirstKernel || kernel != kConvKernel)
    r.fail("has a convolutional network of other kernel widths");
  impl.input_dims = static_cast<Eigen::Index>(r.count(100000));
  impl.output_dims = static_cast<Eigen::Index>(r.count(100000));
  if (impl.input_dims < 1 || impl.output_dims < 1) r.fail("has a network without inputs or outputs");
  impl.scale = detail::TargetScale::read(r, impl.output_dims);
  const std::uint64_t needed = parameter_count(impl.input_dims, impl.output_dims, o.channels, o.depth);
  if (needed > r.remaining() / sizeof(float)) r.fail("is truncated (network parameters)");
  impl.net = detail::with_depth<kMaxDepth>(
      o.depth, [&](auto d) { return build_depth<decltype(d)::value>(o, impl.input_dims, impl.output_dims); });
  std::visit([&](auto& net) { detail::read_parameters(net, r); }, impl.net);
  return out;
}

}  // namespace talkhead::nn
