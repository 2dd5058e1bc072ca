#include "methods/sparse_sgpdm.hpp"

#include <optional>

#include "audio/features.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "phonetics/phones.hpp"
#include "phonetics/viseme_context.hpp"
#include "core/log.hpp"

namespace talkhead {
namespace {

Eigen::MatrixXd observation(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones, int audio_context,
                            int label_context, int label_step) {
  Eigen::MatrixXd y = stack_context(audio, audio_context);
  const auto offsets = context_offsets(label_context, label_step);
  if (offsets.empty()) return y;
  Eigen::MatrixXd v = viseme_context(phones, offsets);
  Eigen::MatrixXd out(y.rows(), y.cols() + v.cols());
  out << y, v;
  return out;
}

class SparseSgpdm : public Method {
 public:
  SparseSgpdm(SparseSgpdmOptions options, gp::Sgpdm model) : options_(options), model_(std::move(model)) {}
  std::string name() const override { return "sgpdm-sparse"; }
  std::string settings() const override {
    return "M=" + std::to_string(options_.inducing) + " d=" + std::to_string(options_.latent_dim) +
           " audio=" + std::to_string(options_.audio_context) + " labels=" + std::to_string(options_.label_context) +
           "/" + std::to_string(options_.label_step);
  }
  bool fits(Eigen::Index audio_dims, Eigen::Index params) const override {
    const auto labels = static_cast<Eigen::Index>(context_offsets(options_.label_context, options_.label_step).size() *
                                                  viseme_classes().size());
    return model_.size() > 0 && model_.visual_vector(0).size() == params &&
           model_.audio_params().log_w.size() == audio_dims * (2 * options_.audio_context + 1) + labels;
  }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                          const SynthesisOptions&) const override {
    SerialBlas serial;
    const Eigen::MatrixXd Y = observation(audio, phones, options_.audio_context, options_.label_context,
                                          options_.label_step);
    gp::Matrix X0(Y.rows(), model_.latent_dim());
    for (Eigen::Index t = 0; t < Y.rows(); ++t) X0.row(t) = model_.nearest_latent(Y.row(t).transpose()).transpose();
    const gp::Matrix X = model_.optimise_sequence(Y, X0, nullptr, options_.inference_iterations);
    Eigen::MatrixXd Z(Y.rows(), model_.visual_vector(0).size());
    for (Eigen::Index t = 0; t < Y.rows(); ++t) Z.row(t) = model_.predict_visual(X.row(t).transpose()).transpose();
    return Z;
  }
  int context_frames() const override { return -1; }  // the whole line
  void write(BinaryWriter& w) const override {
    w.put_string(name());
    for (int v : {options_.inducing, options_.latent_dim, options_.iterations, options_.inference_iterations,
                  options_.audio_context, options_.label_context, options_.label_step})
      w.put<std::int32_t>(v);
    std::string record;
    model_.write(record);
    w.put_string(record);
  }

 private:
  SparseSgpdmOptions options_;
  gp::Sgpdm model_;
};

}  // namespace

void SparseSgpdmOptions::validate() const {
  if (inducing < 2 || inducing > 5000) throw InputError("options", "sgpdm-sparse needs 2..5000 inducing points");
  if (latent_dim < 1 || latent_dim > 64) throw InputError("options", "sgpdm-sparse latent dimension must be in 1..64");
  if (iterations < 0 || inference_iterations < 0) throw InputError("options", "iteration counts must be >= 0");
  if (audio_context < 0 || audio_context > 25 || label_context < 0 || label_context > 25 || label_step < 1 ||
      label_step > 25)
    throw InputError("options", "sgpdm-sparse contexts must be in 0..25 frames, the step in 1..25");
}

MethodPtr train_sparse_sgpdm(const MethodTrainingData& train, const SparseSgpdmOptions& options) {
  options.validate();
  // Serial BLAS throughout (the initial PCA included): a threaded BLAS rounds differently for
  // another thread count, and the model must not depend on it (Determinism.* found it).
  SerialBlas serial;
  std::vector<Eigen::MatrixXd> ys;
  std::vector<int> lengths;
  Eigen::Index rows = 0;
  for (std::size_t s = 0; s < train.audio.size(); ++s) {
    ys.push_back(observation(train.audio[s], train.phones[s], options.audio_context, options.label_context,
                             options.label_step));
    lengths.push_back(static_cast<int>(train.audio[s].rows()));
    rows += train.audio[s].rows();
  }
  if (ys.empty()) throw InputError("training data", "sgpdm-sparse needs training sentences");
  Eigen::MatrixXd Y(rows, ys[0].cols()), Z(rows, train.visual[0].cols());
  Eigen::Index r = 0;
  for (std::size_t s = 0; s < ys.size(); ++s) {
    Y.middleRows(r, ys[s].rows()) = ys[s];
    Z.middleRows(r, ys[s].rows()) = train.visual[s];
    r += ys[s].rows();
  }
  gp::SgpdmOptions o;
  o.latent_dim = options.latent_dim;
  o.inducing = options.inducing;
  o.optimise.max_iterations = options.iterations;
  o.inference.max_iterations = options.inference_iterations;
  gp::TrainReport report;
  gp::Sgpdm model = gp::Sgpdm::train(Y, Z, lengths, o, "sgpdm-sparse", &report);
  logger().info("sgpdm-sparse: {} frames, {} inducing points; {} iterations, {} evaluations{}, objective {:.1f} -> {:.1f}, "
               "{} factorisations needed more jitter",
               rows, options.inducing, report.optimiser.iterations, report.optimiser.evaluations,
               report.optimiser.converged ? " (converged)" : "", report.initial_objective, report.final_objective,
               report.jitter_events);
  return std::make_shared<SparseSgpdm>(options, std::move(model));
}

MethodPtr read_sparse_sgpdm(BinaryReader& r) {
  SparseSgpdmOptions o;
  for (int* v : {&o.inducing, &o.latent_dim, &o.iterations, &o.inference_iterations, &o.audio_context,
                 &o.label_context, &o.label_step})
    *v = r.get<std::int32_t>();
  try {
    o.validate();
  } catch (const InputError&) {
    r.fail("has bad sgpdm-sparse settings");
  }
  const std::string_view record = r.view();
  std::size_t pos = 0;
  std::optional<gp::Sgpdm> model;
  try {
    model = gp::Sgpdm::read(record, pos, "sgpdm-sparse");
  } catch (const InputError& e) {
    r.fail(std::string("has a bad sgpdm-sparse model (") + e.what() + ")");
  }
  if (model->size() < 2 || (model->inducing().rows() == 0 && model->size() > o.inducing))
    r.fail("has an sgpdm-sparse model without inducing points");
  return std::make_shared<SparseSgpdm>(o, std::move(*model));
}

}  // namespace talkhead
