// Training of the talking head: AAM, fits, the other methods, VLMM, per-state SGPDMs.
#include <algorithm>
#include <cmath>
#include <atomic>
#include <chrono>
#include <new>
#include <map>
#include <random>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/failpoint.hpp"
#include "core/parallel.hpp"
#include "core/progress.hpp"
#include "core/text.hpp"
#include "face/landmarks.hpp"
#include "model/talking_head.hpp"
#include "phonetics/phones.hpp"
#include "core/log.hpp"
#include "core/frame_rate.hpp"

namespace talkhead {
namespace {

std::vector<TokenSequence> tokens_of(const std::vector<SentenceData>& sentences) {
  std::vector<TokenSequence> out;
  for (const auto& s : sentences) {
    TokenSequence t;
    for (const auto& l : s.labels) t.push_back(l.phone);
    out.push_back(std::move(t));
  }
  return out;
}

// Phoneme switching: every maximal run of one phone is a sub-sequence of that phone's state.
std::vector<std::vector<SubSequence>> phone_runs(const Vlmm& vlmm, const std::vector<TokenSequence>& seqs) {
  std::vector<std::vector<SubSequence>> out(vlmm.state_count());
  for (std::size_t s = 0; s < seqs.size(); ++s)
    for (std::size_t a = 0; a < seqs[s].size();) {
      std::size_t b = a;
      while (b < seqs[s].size() && seqs[s][b] == seqs[s][a]) ++b;
      int state = vlmm.find_state({vlmm.token_id(seqs[s][a])});
      if (state > 0) out[state].push_back({s, a, b});
      a = b;
    }
  return out;
}

// Whole sub-sequences in a seeded random order until `cap` frames.
std::vector<SubSequence> capped(std::vector<SubSequence> subs, int cap, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i + 1 < subs.size(); ++i) std::swap(subs[i], subs[i + rng() % (subs.size() - i)]);
  std::vector<SubSequence> out;
  int frames = 0;
  for (const auto& s : subs) {
    int len = static_cast<int>(s.end - s.start);
    if (frames + len > cap) continue;
    out.push_back(s);
    frames += len;
  }
  return out;
}

int frames_of(const std::vector<SubSequence>& subs) {
  int n = 0;
  for (const auto& s : subs) n += static_cast<int>(s.end - s.start);
  return n;
}

}  // namespace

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
  const auto t0 = std::chrono::steady_clock::now();
  options.validate();
  if (validation.size() != validation_media.size())
    throw std::invalid_argument("TalkingHeadModel::train: validation sentences and media differ");
  if (sentences.size() < 2) throw InputError("training data", "at least 2 training sentences are needed");
  TalkingHeadModel m;
  SsgpdmVlmm& core = *m.ssgpdm_;
  core.switching = options.switching;
  m.pose_normalise_ = options.pose_normalise;
  core.audio_context = options.audio_context;
  core.label_context = options.label_context;
  core.label_step = options.label_step;

  // 1. AAM on prototype frames, then fits of every training frame.
  logger().info("building the appearance model");
  AamBuildReport aam_report;
  m.aam_ = build_appearance_model(media, select_prototypes(sentences, options.prototypes), options.aam, &aam_report);
  core.visual_params = m.aam_.params();
  core.audio_dims = sentences[0].audio.cols();
  logger().info("AAM: {} prototypes, {} parameters; fitting {} sentences", aam_report.prototypes, m.aam_.params(),
               media.size());
  std::vector<SentenceFit> fits = fit_sentences(m.aam_, media, cache);
  const double frontend_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // 2. Normalisations: audio per coefficient; visual by the first mode's sd; poses per sentence.
  m.visual_scale_ = m.aam_.param_sd()[0];
  std::vector<Eigen::MatrixXd> visual(sentences.size());
  m.mean_offset_ = Eigen::RowVectorXd::Zero(m.aam_.params());
  std::size_t frames = 0, no_face = 0;
  Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(sentences[0].audio.cols());
  Eigen::RowVectorXd sq = sum;
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    trim_to_frames(fits[i], sentences[i].frames, media[i].string());
    Eigen::MatrixXd p = fits[i].params;
    Eigen::RowVectorXd mean = options.pose_normalise ? normalise_pose(p) : Eigen::RowVectorXd::Zero(p.cols());
    m.mean_offset_ += mean / static_cast<double>(sentences.size());
    visual[i] = p / m.visual_scale_;
    frames += sentences[i].frames;
    no_face += std::count(fits[i].failed.begin(), fits[i].failed.end(), true);
    sum += sentences[i].audio.colwise().sum();
    sq += sentences[i].audio.array().square().matrix().colwise().sum();
  }
  m.audio_mean_ = sum / static_cast<double>(frames);
  m.audio_sd_ = ((sq / static_cast<double>(frames)).array() - m.audio_mean_.array().square()).sqrt().max(1e-6);
  m.background_ = decode_video(media[0], {kFrameRate, true}).frames.at(0).image;
  m.background_pose_ = fits[0].poses[0];
  // The points the AAM does not model stay where they are in the background frame (live
  // animation gives all 68 points); an undetected face leaves them out.
  if (auto marks = LandmarkDetector().detect(m.background_)) m.background_landmarks_ = *marks;

  // The other methods on the same features, settings chosen on the validation sentences.
  MethodTrainingData method_train, method_validation;
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    method_train.audio.push_back(m.normalise_audio(sentences[i].audio));
    method_train.visual.push_back(visual[i]);
    method_train.phones.push_back(tokens_of({sentences[i]})[0]);
  }
  if (!validation.empty()) {
    auto vfits = fit_sentences(m.aam_, validation_media, cache);
    for (std::size_t i = 0; i < validation.size(); ++i) {
      trim_to_frames(vfits[i], validation[i].frames, validation_media[i].string());
      method_validation.audio.push_back(m.normalise_audio(validation[i].audio));
      method_validation.visual.push_back(m.ground_truth(vfits[i]));
      method_validation.phones.push_back(tokens_of({validation[i]})[0]);
    }
  }
  std::vector<std::pair<std::string, double>> method_seconds;
  m.trained_ = train_methods(method_train, method_validation, options.methods, &method_seconds);

  // 3. Switching states and their training sub-sequences.
  auto tokens = tokens_of(sentences);
  std::vector<std::vector<SubSequence>> subs;
  if (options.switching == Switching::vlmm) {
    core.vlmm = Vlmm::train(tokens, options.vlmm);
    subs = core.vlmm.training_subsequences(tokens);
  } else {
    VlmmOptions phones;  // every phone a state of memory 1, nothing pruned
    phones.max_memory = 1;
    phones.threshold = 0;
    phones.min_count = 1;
    core.vlmm = Vlmm::train(tokens, phones);
    subs = phone_runs(core.vlmm, tokens);
  }
  const std::size_t S = core.vlmm.state_count();
  // The start state serves unseen phones and states with no trained suffix: all data.
  std::vector<SubSequence> everything;
  for (const auto& v : subs) everything.insert(everything.end(), v.begin(), v.end());
  subs[Vlmm::kStart] = everything;

  // 4. One SGPDM per state with enough data, in parallel across states (none when the
  // methods asked for are others: the VLMM still labels each frame's state).
  std::vector<std::size_t> todo;
  const bool trains_state_models = options.trains_state_models();
  for (std::size_t s = 0; s < S && trains_state_models; ++s)
    if (frames_of(subs[s]) >= options.min_frames_per_state && subs[s].size() >= 2) todo.push_back(s);
  StateModels::Models models(S);
  std::vector<std::exception_ptr> errors(S);
  std::atomic<bool> out_of_memory = false;
  std::vector<Eigen::MatrixXd> inputs(sentences.size());  // what the state models see, per sentence
  for (std::size_t i = 0; i < sentences.size(); ++i) inputs[i] = m.state_audio(sentences[i].audio, sentences[i].labels);
  std::vector<std::optional<StateTrainReport>> state_reports(S);
  logger().info("training {} state models ({} states)", todo.size(), S);
  Progress progress("SGPDM states", todo.size());
  const auto t_states = std::chrono::steady_clock::now();
  {
    SerialBlas serial;
#pragma omp parallel for schedule(dynamic)
    for (std::size_t j = 0; j < todo.size(); ++j) {
      const std::size_t s = todo[j];
      try {
        failpoint("state-model");
        auto chosen = capped(subs[s], options.max_frames_per_state, options.seed * 1000003 + s);
        const int n = frames_of(chosen);
        gp::Matrix Y(n, inputs[0].cols()), Z(n, m.aam_.params());
        std::vector<int> lengths;
        int row = 0;
        for (const auto& sub : chosen) {
          for (std::size_t t = sub.start; t < sub.end; ++t, ++row) {
            Y.row(row) = inputs[sub.sequence].row(t);
            Z.row(row) = visual[sub.sequence].row(t);
          }
          lengths.push_back(static_cast<int>(sub.end - sub.start));
        }
        gp::TrainReport gr;
        models[s] = gp::Sgpdm::train(Y, Z, lengths, options.sgpdm, "state " + core.vlmm.context_text(s), &gr);
        state_reports[s] = StateTrainReport{static_cast<int>(s), n, static_cast<int>(lengths.size()),
                                            gr.optimiser.iterations, gr.optimiser.evaluations, gr.optimiser.converged,
                                            gr.initial_objective, gr.final_objective};
      } catch (const std::bad_alloc&) {
        out_of_memory = true;
      } catch (...) {  // nothing may leave the parallel region; too degenerate to model: falls back
        const std::string state = s == Vlmm::kStart ? "the start state" : "state " + core.vlmm.context_text(s);
        errors[s] = std::make_exception_ptr(item_error(state, "training its model"));
      }
      progress.tick();
    }
  }
  if (out_of_memory) throw InputError("training data", "out of memory while training the state models");
  const double sgpdm_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_states).count();
  if (!models[Vlmm::kStart] && trains_state_models) {
    if (errors[Vlmm::kStart]) std::rethrow_exception(errors[Vlmm::kStart]);
    throw InputError("training data", "too little data to train the start state's model");
  }

  // 5. Fallback: the longest proper suffix of a state's context that has a model.
  core.fallback.assign(S, Vlmm::kStart);
  std::size_t fallen = 0;
  for (std::size_t s = 0; s < S; ++s) {
    if (models[s]) {
      core.fallback[s] = static_cast<int>(s);
      continue;
    }
    std::vector<int> ctx = core.vlmm.context(s);
    while (!ctx.empty()) {
      ctx.erase(ctx.begin());
      int t = core.vlmm.find_state(ctx);
      if (t >= 0 && models[t]) {
        core.fallback[s] = t;
        break;
      }
    }
    ++fallen;
  }
  const bool state_models = models[Vlmm::kStart].has_value();
  core.models = StateModels(std::move(models));
  m.assemble_methods(state_models);
  if (m.methods().empty()) throw InputError("--methods", "names no method this training makes");
  if (m.has_state_models()) {
    m.reference_ = m.sample_training_frames(kReferenceFrames);
  } else {  // the training frames themselves
    std::vector<std::size_t> rows;
    for (const auto& v : visual) rows.push_back(static_cast<std::size_t>(v.rows()));
    if (frames == 0) throw InputError("training data", "has no frames");
    m.reference_ = evenly_sampled(rows, m.aam_.params(), kReferenceFrames,
                                  [&](std::size_t s, std::size_t r) -> Eigen::RowVectorXd {
                                    return visual[s].row(static_cast<Eigen::Index>(r));
                                  });
  }
  // As the model file requires: finite, in [0, 200] dB (a perfect fit's PSNR is infinite).
  for (const auto& f : fits)
    if (!std::isnan(f.psnr_db)) m.training_fit_psnr_.push_back(std::clamp(f.psnr_db, 0.0, 200.0));
  std::sort(m.training_fit_psnr_.begin(), m.training_fit_psnr_.end());

  if (report) {
    report->sentences = sentences.size();
    report->frames = frames;
    report->states = S;
    report->trained = S - fallen;
    report->fallen_back = fallen;
    report->no_face_frames = no_face;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report->frontend_seconds = frontend_seconds;
    report->sgpdm_seconds = sgpdm_seconds;
    report->method_seconds = method_seconds;
    for (const auto& r : state_reports)
      if (r) report->state_models.push_back(*r);
  }
  return m;
}

}  // namespace talkhead
