#include "pipeline/training.hpp"

#include <chrono>
#include <stdexcept>

#include "core/error.hpp"
#include "eval/evaluate.hpp"

namespace talkhead {

TalkingHeadModel train_model(const PreparedSplit& train, const TrainOptions& options, const Cache& cache,
                             TrainReport* report, const PreparedSplit& validation, const PreparedSplit& recognised) {
  if (!recognised.sentences.empty() && recognised.media != validation.media)
    throw std::invalid_argument("train_model: validation and recognised sentences differ");
  TalkingHeadModel model =
      TalkingHeadModel::train(train.sentences, train.media, options, cache, report, validation.sentences, validation.media);
  if (validation.sentences.empty()) return model;
  const auto t0 = std::chrono::steady_clock::now();
  model.set_method_scores(score_methods(model, validation.sentences, recognised.sentences, validation.media, cache));
  if (report) {
    report->scoring_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report->seconds += report->scoring_seconds;
  }
  return model;
}

TrainOptions resolved_train_options(const TrainRequest& request) {
  TrainOptions o = request.options;
  if (request.paper) o.use_paper_configuration();
  o.methods.share_network_options(o.seed);
  o.validate();
  return o;
}

namespace {

nlohmann::json network_json(const nn::WindowNetworkOptions& n) {
  return {{"input_context", n.input_context}, {"output_context", n.output_context}, {"hidden", n.hidden},
          {"depth", n.depth},                 {"dropout", n.dropout},               {"learning_rate", n.learning_rate},
          {"weight_decay", n.weight_decay},   {"batch", n.batch},                   {"max_epochs", n.max_epochs},
          {"patience", n.patience},           {"seed", n.seed}};
}

}  // namespace

nlohmann::json train_options_json(const TrainOptions& o) {
  const MethodOptions& m = o.methods;
  return {{"switching", o.switching == Switching::vlmm ? "vlmm" : "phoneme"},
          {"seed", o.seed},
          {"max_frames_per_state", o.max_frames_per_state},
          {"min_frames_per_state", o.min_frames_per_state},
          {"audio_context", o.audio_context},
          {"label_context", o.label_context},
          {"label_step", o.label_step},
          {"pose_normalise", o.pose_normalise},
          {"sgpdm", {{"latent_dim", o.sgpdm.latent_dim}, {"dynamics_snr", o.sgpdm.dynamics_snr},
                     {"back_constraints", o.sgpdm.back_constraints}, {"inducing", o.sgpdm.inducing},
                     {"max_iterations", o.sgpdm.optimise.max_iterations}}},
          {"aam", {{"texture_scale", o.aam.texture_scale}}},
          {"prototypes", {{"per_phone", o.prototypes.per_phone}, {"silence", o.prototypes.silence}}},
          {"networks", m.networks},
          {"dnn_window", network_json(m.phone_network)},
          {"dnn_window_phones_with_audio", m.phone_network_audio},
          {"dnn_window_audio", network_json(m.audio_network)},
          {"dnn_stream", m.stream_network_on ? network_json(m.stream_network) : nlohmann::json()},
          {"stream_lookahead", m.stream_lookahead},
          {"sgpdm_sparse", m.sparse_sgpdm_on},
          {"methods", m.only}};
}

TalkingHeadModel train_from_corpus(const TrainRequest& request, const Cache& cache, TrainReport* report) {
  const TrainOptions options = resolved_train_options(request);
  auto prepare = [&](const std::filesystem::path& split, bool recognise) {
    PreparedSplit p = prepare_split(request.corpus, split, request.frontend, cache, request.skip_bad, recognise);
    if (request.skipped)
      for (const auto& s : p.skipped) request.skipped(s);
    return p;
  };
  const PreparedSplit train = prepare(request.split, false);
  PreparedSplit validation, recognised;  // the same sentences by phone recognition, to score methods without text
  if (!request.validation.empty()) {
    validation = prepare(request.validation, false);
    recognised = prepare(request.validation, true);
    if (recognised.media != validation.media)
      throw InputError(request.validation.string(), "sentences differ between label kinds");
  }
  return train_model(train, options, cache, report, validation, recognised);
}

}  // namespace talkhead
