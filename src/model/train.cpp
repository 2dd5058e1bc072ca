// Training of the talking head: its options, and train() on prepared sentences through the
// training graph (model/training_graph.hpp) run on this machine.
#include "core/error.hpp"
#include "model/talking_head.hpp"
#include "frontend/utterances.hpp"
#include "model/training_graph.hpp"
#include "phonetics/phones.hpp"

namespace talkhead {

void TrainOptions::use_paper_configuration() {
  TrainOptions& o = *this;
  o.switching = Switching::vlmm;
  o.sgpdm.optimiser = gp::Optimiser::scg;
  o.sgpdm.latent_dim = 6;
  o.sgpdm.dynamics_snr = 100.0;
  o.sgpdm.init = gp::LatentInit::pca;
  o.sgpdm.back_constraints = false;
  o.sgpdm.inducing = 0;
  o.prototypes.per_phone = 4;
  o.prototypes.silence = 1;
  o.audio_context = 0;
  o.label_context = 0;
}

bool TrainOptions::trains_state_models() const {
  if (methods.only.empty()) return true;
  for (const auto& name : methods.only)
    if (const MethodType* t = find_method_type(name); t && t->state_models) return true;
  return false;
}

void TrainOptions::validate() const {
  vlmm.validate(phone_set().size());  // the alphabet is at most every phone and silence
  sgpdm.validate();
  aam.validate();
  prototypes.validate();
  methods.validate();
  if (min_frames_per_state < 2) throw InputError("options", "min frames per state must be >= 2");
  if (audio_context < 0 || audio_context > 25) throw InputError("options", "audio context must be in 0..25 frames");
  if (label_context < 0 || label_context > 25) throw InputError("options", "label context must be in 0..25 frames");
  if (label_step < 1 || label_step > 25) throw InputError("options", "label context step must be in 1..25 frames");
  if (max_frames_per_state < min_frames_per_state)
    throw InputError("options", "max frames per state must be >= min frames per state");
}

TalkingHeadModel TalkingHeadModel::train(const std::vector<SentenceData>& sentences,
                                         const std::vector<std::filesystem::path>& media,
                                         const TrainOptions& options, const Cache& cache, TrainReport* report,
                                         const std::vector<SentenceData>& validation,
                                         const std::vector<std::filesystem::path>& validation_media) {
  options.validate();
  if (sentences.size() != media.size())
    throw std::invalid_argument("TalkingHeadModel::train: sentences and media differ");
  if (validation.size() != validation_media.size())
    throw std::invalid_argument("TalkingHeadModel::train: validation sentences and media differ");
  if (utterance_count(sentences) < 2) throw InputError("training data", kTooFewUtterances);
  auto split = [](const std::vector<SentenceData>& s, const std::vector<std::filesystem::path>& m) {
    PreparedSplit p{s, m, {}, {}};
    for (std::size_t i = 0; i < s.size(); ++i) p.positions.push_back(i);
    return p;
  };
  const TaskGraph graph =
      training_graph(TrainingSource::of(split(sentences, media), split(validation, validation_media)), options, cache);
  LocalRunOptions run_options;
  run_options.progress_label = "training";
  const LocalRun run = run_locally(graph, run_options);
  TalkingHeadModel m = trained_model(run.results, run.timings, report);
  if (report) report->seconds = run.seconds;
  return m;
}

}  // namespace talkhead
