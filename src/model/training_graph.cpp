// The talking head's training tasks: each reads its inputs' bytes and returns its own.
#include "model/training_graph.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <memory>
#include <new>
#include <random>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/failpoint.hpp"
#include "core/frame_rate.hpp"
#include "core/log.hpp"
#include "core/text.hpp"
#include "face/landmarks.hpp"
#include "frontend/utterances.hpp"
#include "model/versions.hpp"

namespace talkhead {

const char* to_string(TrainingPart part) {
  switch (part) {
    case TrainingPart::train: return "train";
    case TrainingPart::validation: return "validation";
    case TrainingPart::recognised: return "recognised";
  }
  return "?";
}

namespace {
bool of_train(const TrainingSource& s, TrainingPart part) {
  return part == TrainingPart::train || (part == TrainingPart::recognised && s.recognised_of_train);
}
}  // namespace

const std::vector<double>& TrainingSource::seconds(TrainingPart part) const {
  return of_train(*this, part) ? train_seconds : validation_seconds;
}

std::vector<std::pair<std::size_t, std::size_t>> TrainingSource::chunks(TrainingPart part) const {
  return training::chunk_plan(of_train(*this, part) ? train : validation, seconds(part));
}

TrainingSource TrainingSource::of(const PreparedSplit& train, const PreparedSplit& validation,
                                  const PreparedSplit& recognised) {
  auto parts = std::make_shared<const std::array<PreparedSplit, 3>>(std::array{train, validation, recognised});
  TrainingSource s;
  s.train = train.sentences.size();
  s.validation = validation.sentences.size();
  s.recognised = !recognised.sentences.empty();
  for (const auto& d : train.sentences) s.train_seconds.push_back(static_cast<double>(d.frames) / kFrameRate);
  for (const auto& d : validation.sentences) s.validation_seconds.push_back(static_cast<double>(d.frames) / kFrameRate);
  s.prepare = [parts](TrainingPart part, std::size_t first, std::size_t last) {
    const PreparedSplit& all = (*parts)[static_cast<std::size_t>(part)];
    PreparedSplit p;
    for (std::size_t i = first; i < last && i < all.sentences.size(); ++i) {
      p.sentences.push_back(all.sentences[i]);
      p.media.push_back(all.media.at(i));
      p.positions.push_back(i < all.positions.size() ? all.positions[i] : i);
    }
    if (first == 0) p.skipped = all.skipped;  // listed once
    return p;
  };
  return s;
}

namespace training {

std::vector<std::pair<std::size_t, std::size_t>> chunk_plan(std::size_t sentences, const std::vector<double>& seconds) {
  if (!seconds.empty() && seconds.size() != sentences)
    throw std::invalid_argument("chunk_plan: one duration per sentence, or none");
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t first = 0;
  double length = 0;
  for (std::size_t i = 0; i < sentences; ++i) {
    const double here = seconds.empty() ? 0.0 : seconds[i];
    if (is_long_take(here) && i > first) {
      out.emplace_back(first, i);
      first = i;
      length = 0;
    }
    length += here;
    if (i + 1 - first == kChunk || length >= kChunkSeconds || i + 1 == sentences) {
      out.emplace_back(first, i + 1);
      first = i + 1;
      length = 0;
    }
  }
  return out;
}

std::string chunk_id(const std::string& stage, TrainingPart part, std::size_t k) {
  return stage + "/" + to_string(part) + "/" + std::to_string(k);
}

std::vector<std::string> methods_of(const TrainOptions& options) {
  std::vector<std::string> out;
  if (options.trains_state_models()) {
    const std::string s = options.switching == Switching::vlmm ? "vlmm" : "phoneme";
    out = {"ssgpdm-" + s + "-optimise", "ssgpdm-" + s + "-predict"};
  }
  for (const auto& t : method_types())
    if (t.train && options.methods.trains(t)) out.push_back(t.name);
  return out;
}

}  // namespace training

namespace {

using training::chunk_id;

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

constexpr const char* kOrigin = "training task";

BinaryReader reader_of(const std::string& bytes, const std::string& what) {
  return BinaryReader(bytes, 0, bytes.size(), kOrigin, what);
}

void put_matrices(BinaryWriter& w, const std::vector<Eigen::MatrixXd>& ms) {
  w.put<std::uint64_t>(ms.size());
  for (const auto& m : ms) w.put_matrix(m);
}

std::vector<Eigen::MatrixXd> matrices(BinaryReader& r) {
  std::vector<Eigen::MatrixXd> out(r.count(1u << 24));
  for (auto& m : out) m = r.matrix();
  return out;
}

void put_method_data(BinaryWriter& w, const MethodTrainingData& d) {
  put_matrices(w, d.audio);
  put_matrices(w, d.visual);
  w.put<std::uint64_t>(d.phones.size());
  for (const auto& p : d.phones) {
    w.put<std::uint64_t>(p.size());
    for (const auto& x : p) w.put_string(x);
  }
  put_matrices(w, d.other_voices);
}

MethodTrainingData method_data(BinaryReader& r) {
  MethodTrainingData d;
  d.audio = matrices(r);
  d.visual = matrices(r);
  d.phones.resize(r.count(1u << 24));
  for (auto& p : d.phones) {
    p.resize(r.count(1u << 28));
    for (auto& x : p) x = r.string();
  }
  d.other_voices = matrices(r);
  if (!d.other_voices.empty() && d.other_voices.size() != d.audio.size()) r.fail("has other voices of another count");
  return d;
}

void put_error(BinaryWriter& w, const InputError& e) {
  w.put_string(e.file());
  w.put_string(e.problem());
}

InputError error_of(BinaryReader& r) {
  std::string file = r.string();
  return InputError(file, r.string());
}

// One part's chunks of front-end results, in order.
PreparedSplit joined(const std::vector<const std::string*>& chunks) {
  PreparedSplit out;
  for (const std::string* bytes : chunks) {
    PreparedSplit p = deserialise_prepared(*bytes, kOrigin);
    std::move(p.sentences.begin(), p.sentences.end(), std::back_inserter(out.sentences));
    std::move(p.media.begin(), p.media.end(), std::back_inserter(out.media));
    out.positions.insert(out.positions.end(), p.positions.begin(), p.positions.end());
    std::move(p.skipped.begin(), p.skipped.end(), std::back_inserter(out.skipped));
  }
  return out;
}

std::vector<const std::string*> chunk_inputs(const TaskInputs& in, const std::string& stage, TrainingPart part,
                                             std::size_t n) {
  std::vector<const std::string*> out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(&in.at(chunk_id(stage, part, k)));
  return out;
}

std::vector<SentenceFit> fits_of(const std::vector<const std::string*>& chunks) {
  std::vector<SentenceFit> out;
  for (const std::string* bytes : chunks) {
    BinaryReader r = reader_of(*bytes, "fits");
    for (auto n = r.count(1u << 24); n > 0; --n) out.push_back(deserialise_fit(r.string(), kOrigin));
  }
  return out;
}

AppearanceModel aam_of(const std::string& bytes) {
  std::size_t pos = 0;
  return AppearanceModel::read(bytes, pos, kOrigin);
}

}  // namespace

PreparedSplit prepared_part(const TaskInputs& inputs, TrainingPart part, std::size_t chunks) {
  return joined(chunk_inputs(inputs, "frontend", part, chunks));
}

std::vector<SentenceFit> fitted_part(const TaskInputs& inputs, TrainingPart part, std::size_t chunks) {
  return fits_of(chunk_inputs(inputs, "fits", part, chunks));
}

PreparedSplit prepared_part(const std::map<std::string, std::string>& results, TrainingPart part) {
  std::vector<const std::string*> chunks;
  for (std::size_t k = 0;; ++k) {
    const auto it = results.find(chunk_id("frontend", part, k));
    if (it == results.end()) break;
    chunks.push_back(&it->second);
  }
  return joined(chunks);
}

namespace {

// Each utterance in another voice for the networks (MethodTrainingData::other_voices): the one
// voice_of() chooses by its name (a one-utterance file brings only that one), so a training of
// N utterances learns from N more, whatever the number of voices. None without voices.
std::vector<Eigen::MatrixXd> other_voice_copies(const std::vector<SentenceData>& sentences, const TalkingHeadModel& m,
                                           std::uint64_t seed) {
  std::vector<Eigen::MatrixXd> out;
  for (const auto& s : sentences) {
    if (s.other_voices.empty()) return {};
    const std::size_t pick = s.other_voices.size() == 1 ? 0 : voice_of(s.name, seed, s.other_voices.size());
    out.push_back(m.normalise_audio(s.other_voices[pick]));
  }
  return out;
}

// The speaker's voice profile (audio/voice_profile.hpp): the training utterances' speech, in
// every other voice of --dnn-voices made for them too (the networks learn each utterance in
// one of those), which also moves the margin of a foreign voice out; calibrated on the
// held-out utterances'. Empty when either is too little to judge a voice by.
VoiceProfile speaker_voice(const std::vector<SentenceData>& train, const std::vector<SentenceData>& held_out) {
  std::vector<Eigen::MatrixXd> parts;
  Eigen::Index rows = 0;
  bool learnt_voices = false;
  for (const auto& s : train) {
    learnt_voices = learnt_voices || !s.other_voices.empty();
    std::vector<const FeatureMatrix*> voices = {&s.audio};
    for (const auto& v : s.other_voices) voices.push_back(&v);
    for (const FeatureMatrix* audio : voices) {
      parts.push_back(TalkingHeadModel::speech_frames(*audio, s.labels));
      rows += parts.back().rows();
    }
  }
  std::vector<Eigen::MatrixXd> own;
  for (const auto& s : held_out) own.push_back(TalkingHeadModel::speech_frames(s.audio, s.labels));
  if (parts.empty() || own.empty()) return {};
  Eigen::MatrixXd all(rows, parts[0].cols());
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    all.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  try {
    VoiceProfile profile = VoiceProfile::build(all);
    profile.calibrate(own, learnt_voices ? VoiceProfile::kForeignRatioLearntVoices : VoiceProfile::kForeignRatio);
    return profile;
  } catch (const std::invalid_argument&) {  // too little speech on either side
    return {};
  }
}

}  // namespace

// The steps, with the model's private parts in reach.
class TrainingSteps {
 public:
  // What the features task hands to the methods, the state models and the model.
  struct Features {
    TalkingHeadModel base;  // normalisations, background, fit PSNRs, VLMM (no AAM)
    MethodTrainingData train, validation;
    std::vector<Eigen::MatrixXd> state_inputs;  // per training sentence
    std::vector<std::vector<SubSequence>> subs;  // per state
    std::vector<std::size_t> todo;               // the states with enough data for a model
    std::uint64_t sentences = 0, utterances = 0, frames = 0, no_face = 0;
    DataCoverage coverage;
    std::vector<std::string> held_out;  // utterances held out to validate (hold_out_utterances)
    std::vector<FileSpeech> files;      // each training file's speech
  };

  static TalkingHeadModel skeleton(const TrainOptions& options) {
    TalkingHeadModel m;
    SsgpdmVlmm& core = *m.ssgpdm_;
    core.switching = options.switching;
    m.pose_normalise_ = options.pose_normalise;
    core.audio_context = options.audio_context;
    core.label_context = options.label_context;
    core.label_step = options.label_step;
    return m;
  }

  // Prototype frames drawn from the labels, marked up, and the AAM built on them.
  static std::string aam(const PreparedSplit& train, const TrainOptions& options) {
    // Before any work on the faces: the first task that sees every training sentence.
    if (utterance_count(train.sentences) < 2) throw InputError("training data", kTooFewUtterances);
    logger().info("building the appearance model");
    AamBuildReport report;
    const AppearanceModel aam =
        build_appearance_model(train.media, select_prototypes(train.sentences, options.prototypes), options.aam, &report);
    logger().info("AAM: {} prototypes, {} parameters", report.prototypes, aam.params());
    std::string out;
    aam.write(out);
    return out;
  }

  static std::string fits(const std::string& aam_bytes, const PreparedSplit& chunk, const Cache& cache) {
    std::vector<SentenceFit> fits = fit_sentences(aam_of(aam_bytes), chunk.media, cache);
    BinaryWriter w;
    w.put<std::uint64_t>(fits.size());
    for (std::size_t i = 0; i < fits.size(); ++i) {
      trim_to_frames(fits[i], chunk.sentences[i].frames, chunk.media[i].string());
      w.put_string(serialise_fit(fits[i]));
    }
    return w.bytes();
  }

  static std::string features(const std::string& aam_bytes, PreparedSplit train, std::vector<SentenceFit> fits,
                              PreparedSplit validation, std::vector<SentenceFit> vfits, const TrainOptions& options) {
    // Everything below counts in utterances: a long take is several (frontend/utterances.hpp).
    const std::size_t files = train.sentences.size();
    std::vector<double> file_psnr;  // one per file, not per utterance
    for (const auto& fit : fits) file_psnr.push_back(fit.psnr_db);
    std::vector<FileSpeech> speech = file_speech(train.sentences);
    cut_into_utterances(train, &fits);
    cut_into_utterances(validation, &vfits);
    std::vector<std::string> held_out;
    if (options.hold_out_utterances && validation.sentences.empty()) {
      validation = hold_out_utterances(train, &fits, &vfits, options.seed);
      for (const auto& u : validation.sentences) held_out.push_back(u.name);
    }
    const auto& sentences = train.sentences;
    if (sentences.size() < 2) throw InputError("training data", kTooFewUtterances);
    const AppearanceModel aam = aam_of(aam_bytes);
    Features f;
    f.base = skeleton(options);
    f.held_out = std::move(held_out);
    f.files = std::move(speech);
    f.coverage = data_coverage(sentences);
    TalkingHeadModel& m = f.base;
    SsgpdmVlmm& core = *m.ssgpdm_;
    core.visual_params = aam.params();
    core.audio_dims = sentences[0].audio.cols();
    // Normalisations: audio per coefficient; visual by the first mode's sd; poses per sentence.
    m.visual_scale_ = aam.param_sd()[0];
    std::vector<Eigen::MatrixXd> visual(sentences.size());
    m.mean_offset_ = Eigen::RowVectorXd::Zero(aam.params());
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(sentences[0].audio.cols());
    Eigen::RowVectorXd sq = sum;
    for (std::size_t i = 0; i < sentences.size(); ++i) {
      Eigen::MatrixXd p = fits[i].params;
      Eigen::RowVectorXd mean = options.pose_normalise ? normalise_pose(p) : Eigen::RowVectorXd::Zero(p.cols());
      m.mean_offset_ += mean / static_cast<double>(sentences.size());
      visual[i] = p / m.visual_scale_;
      f.frames += sentences[i].frames;
      f.no_face += std::count(fits[i].failed.begin(), fits[i].failed.end(), true);
      sum += sentences[i].audio.colwise().sum();
      sq += sentences[i].audio.array().square().matrix().colwise().sum();
    }
    f.sentences = files;
    f.utterances = sentences.size();
    m.audio_mean_ = sum / static_cast<double>(f.frames);
    m.audio_sd_ = ((sq / static_cast<double>(f.frames)).array() - m.audio_mean_.array().square()).sqrt().max(1e-6);
    m.background_ = first_video_frame(train.media[0]);
    m.background_pose_ = fits[0].poses[0];
    // The points the AAM does not model stay where they are in the background frame (live
    // animation gives all 68 points); an undetected face leaves them out.
    if (auto marks = LandmarkDetector().detect(m.background_)) m.background_landmarks_ = *marks;
    // As the model file requires: finite, in [0, 200] dB (a perfect fit's PSNR is infinite).
    for (double psnr : file_psnr)
      if (!std::isnan(psnr)) m.training_fit_psnr_.push_back(std::clamp(psnr, 0.0, 200.0));
    std::sort(m.training_fit_psnr_.begin(), m.training_fit_psnr_.end());
    m.voice_ = speaker_voice(sentences, validation.sentences);

    // The other methods on the same features, settings chosen on the validation sentences.
    for (std::size_t i = 0; i < sentences.size(); ++i) {
      f.train.audio.push_back(m.normalise_audio(sentences[i].audio));
      f.train.visual.push_back(visual[i]);
      f.train.phones.push_back(tokens_of({sentences[i]})[0]);
    }
    f.train.other_voices = other_voice_copies(sentences, m, options.seed);
    m.aam_ = aam;  // for ground_truth; not written with the features
    for (std::size_t i = 0; i < validation.sentences.size(); ++i) {
      f.validation.audio.push_back(m.normalise_audio(validation.sentences[i].audio));
      f.validation.visual.push_back(m.ground_truth(vfits[i]));
      f.validation.phones.push_back(tokens_of({validation.sentences[i]})[0]);
    }

    // Switching states and their training sub-sequences.
    auto tokens = tokens_of(sentences);
    if (options.switching == Switching::vlmm) {
      core.vlmm = Vlmm::train(tokens, options.vlmm);
      f.subs = core.vlmm.training_subsequences(tokens);
    } else {
      VlmmOptions phones;  // every phone a state of memory 1, nothing pruned
      phones.max_memory = 1;
      phones.threshold = 0;
      phones.min_count = 1;
      core.vlmm = Vlmm::train(tokens, phones);
      f.subs = phone_runs(core.vlmm, tokens);
    }
    // The start state serves unseen phones and states with no trained suffix: all data.
    std::vector<SubSequence> everything;
    for (const auto& v : f.subs) everything.insert(everything.end(), v.begin(), v.end());
    f.subs[Vlmm::kStart] = everything;
    // One SGPDM per state with enough data (none when the methods asked for are others: the
    // VLMM still labels each frame's state).
    const bool trains_state_models = options.trains_state_models();
    for (std::size_t s = 0; s < core.vlmm.state_count() && trains_state_models; ++s)
      if (frames_of(f.subs[s]) >= options.min_frames_per_state && f.subs[s].size() >= 2) f.todo.push_back(s);
    for (std::size_t i = 0; i < sentences.size(); ++i)
      f.state_inputs.push_back(m.state_audio(sentences[i].audio, sentences[i].labels));
    return write(f);
  }

  static std::string method(const std::string& features_bytes, const MethodType& row, const TrainOptions& options) {
    const Features f = read(features_bytes);
    BinaryWriter w;
    train_method(row, f.train, f.validation, options.methods)->write(w);
    return w.bytes();
  }

  // The SGPDMs of the states of bucket `bucket`; per state: 0 too degenerate to model (it
  // falls back), 1 its record and its report, 2 out of memory.
  static std::string states(const std::string& features_bytes, const TrainOptions& options, std::size_t bucket) {
    const Features f = read(features_bytes);
    const SsgpdmVlmm& core = *f.base.ssgpdm_;
    BinaryWriter w;
    std::vector<std::size_t> mine;
    for (std::size_t s : f.todo)
      if (s % training::kStateBuckets == bucket) mine.push_back(s);
    w.put<std::uint64_t>(mine.size());
    for (std::size_t s : mine) {
      BinaryWriter e;  // the state's entry, appended whole (an allocation may fail half-way)
      e.put<std::uint64_t>(s);
      const std::string state = s == Vlmm::kStart ? "the start state" : "state " + core.vlmm.context_text(s);
      try {
        failpoint("state-model");
        auto chosen = capped(f.subs[s], options.max_frames_per_state, options.seed * 1000003 + s);
        const int n = frames_of(chosen);
        gp::Matrix Y(n, f.state_inputs[0].cols()), Z(n, f.train.visual[0].cols());
        std::vector<int> lengths;
        int row = 0;
        for (const auto& sub : chosen) {
          for (std::size_t t = sub.start; t < sub.end; ++t, ++row) {
            Y.row(row) = f.state_inputs[sub.sequence].row(t);
            Z.row(row) = f.train.visual[sub.sequence].row(t);
          }
          lengths.push_back(static_cast<int>(sub.end - sub.start));
        }
        gp::TrainReport gr;
        const gp::Sgpdm model = gp::Sgpdm::train(Y, Z, lengths, options.sgpdm, "state " + core.vlmm.context_text(s), &gr);
        std::string record;
        model.write(record);
        e.put<std::uint8_t>(1);
        e.put_string(record);
        for (int v : {n, static_cast<int>(lengths.size()), gr.optimiser.iterations, gr.optimiser.evaluations})
          e.put<std::int32_t>(v);
        e.put<std::uint8_t>(gr.optimiser.converged);
        e.put<double>(gr.initial_objective);
        e.put<double>(gr.final_objective);
        w.put_bytes(e.bytes());
      } catch (const std::bad_alloc&) {
        w.put<std::uint64_t>(s);
        w.put<std::uint8_t>(2);
      } catch (...) {
        w.put<std::uint64_t>(s);
        w.put<std::uint8_t>(0);
        put_error(w, item_error(state, "training its model"));
      }
    }
    return w.bytes();
  }

  struct StateResults {
    StateModels::Models models;
    std::vector<std::optional<InputError>> errors;
    std::vector<StateTrainReport> reports;  // in state order
    bool out_of_memory = false;
  };

  static StateResults state_results(const std::vector<const std::string*>& buckets, std::size_t states) {
    StateResults out;
    out.models.resize(states);
    out.errors.resize(states);
    std::vector<std::optional<StateTrainReport>> reports(states);
    for (const std::string* bytes : buckets) {
      BinaryReader r = reader_of(*bytes, "state models");
      for (auto n = r.count(states); n > 0; --n) {
        const auto s = r.count(states - 1);
        const auto kind = r.get<std::uint8_t>();
        if (kind > 2 || out.models[s] || out.errors[s]) r.fail("has a bad or repeated state entry");
        if (kind == 2) {
          out.out_of_memory = true;
        } else if (kind == 0) {
          out.errors[s] = error_of(r);
        } else {
          const std::string_view record = r.view();
          std::size_t pos = 0;
          out.models[s] = gp::Sgpdm::read(record, pos, kOrigin);
          StateTrainReport t{static_cast<int>(s)};
          t.frames = r.get<std::int32_t>();
          t.sequences = r.get<std::int32_t>();
          t.iterations = r.get<std::int32_t>();
          t.evaluations = r.get<std::int32_t>();
          t.converged = r.get<std::uint8_t>() != 0;
          t.initial_objective = r.get<double>();
          t.final_objective = r.get<double>();
          reports[s] = t;
        }
      }
      if (!r.at_end()) r.fail("has bytes after its last state");
    }
    for (const auto& t : reports)
      if (t) out.reports.push_back(*t);
    return out;
  }

  static std::string model(const std::string& aam_bytes, const std::string& features_bytes,
                           const std::vector<const std::string*>& methods, const std::vector<const std::string*>& buckets,
                           const TrainOptions& options) {
    Features f = read(features_bytes);
    TalkingHeadModel m = std::move(f.base);
    m.aam_ = aam_of(aam_bytes);
    m.built_with_ = library_versions();
    SsgpdmVlmm& core = *m.ssgpdm_;
    const std::size_t S = core.vlmm.state_count();
    StateResults states = state_results(buckets, S);
    if (states.out_of_memory) throw InputError("training data", "out of memory while training the state models");
    if (!states.models[Vlmm::kStart] && options.trains_state_models()) {
      if (states.errors[Vlmm::kStart]) throw *states.errors[Vlmm::kStart];
      throw InputError("training data", "too little data to train the start state's model");
    }
    // Fallback: the longest proper suffix of a state's context that has a model.
    core.fallback.assign(S, Vlmm::kStart);
    for (std::size_t s = 0; s < S; ++s) {
      if (states.models[s]) {
        core.fallback[s] = static_cast<int>(s);
        continue;
      }
      std::vector<int> ctx = core.vlmm.context(s);
      while (!ctx.empty()) {
        ctx.erase(ctx.begin());
        int t = core.vlmm.find_state(ctx);
        if (t >= 0 && states.models[t]) {
          core.fallback[s] = t;
          break;
        }
      }
    }
    const bool state_models = states.models[Vlmm::kStart].has_value();
    core.models = StateModels(std::move(states.models));
    for (const std::string* bytes : methods) {
      BinaryReader r = reader_of(*bytes, "method");
      m.trained_.push_back(read_method(r));
    }
    m.assemble_methods(state_models);
    if (m.methods().empty()) throw InputError("--methods", "names no method this training makes");
    if (m.has_state_models()) {
      m.reference_ = m.sample_training_frames(TalkingHeadModel::kReferenceFrames);
    } else {  // the training frames themselves
      std::vector<std::size_t> rows;
      for (const auto& v : f.train.visual) rows.push_back(static_cast<std::size_t>(v.rows()));
      if (f.frames == 0) throw InputError("training data", "has no frames");
      m.reference_ = TalkingHeadModel::evenly_sampled(rows, m.aam_.params(), TalkingHeadModel::kReferenceFrames,
                                                      [&](std::size_t s, std::size_t r) -> Eigen::RowVectorXd {
                                                        return f.train.visual[s].row(static_cast<Eigen::Index>(r));
                                                      });
    }
    return m.bytes();
  }

  static void report(const std::map<std::string, std::string>& results, TrainReport& report) {
    const Features f = read(results.at("features"));
    const std::size_t S = f.base.ssgpdm_->vlmm.state_count();
    std::vector<const std::string*> buckets;
    for (std::size_t j = 0; j < training::kStateBuckets; ++j) buckets.push_back(&results.at("states/" + std::to_string(j)));
    const StateResults states = state_results(buckets, S);
    report.sentences = f.sentences;
    report.utterances = f.utterances;
    report.coverage = f.coverage;
    report.files = f.files;
    if (!f.held_out.empty()) {
      report.held_out = f.held_out;
      report.held_out_utterances = true;
    }
    report.frames = f.frames;
    report.no_face_frames = f.no_face;
    report.states = S;
    report.trained = static_cast<std::size_t>(
        std::count_if(states.models.begin(), states.models.end(), [](const auto& m) { return m.has_value(); }));
    report.fallen_back = S - report.trained;
    report.state_models = states.reports;
  }

 private:
  static std::string write(const Features& f) {
    const TalkingHeadModel& m = f.base;
    BinaryWriter w;
    w.put_matrix(m.audio_mean_);
    w.put_matrix(m.audio_sd_);
    w.put<double>(m.visual_scale_);
    w.put_matrix(m.mean_offset_);
    w.put<std::int32_t>(m.background_.width);
    w.put<std::int32_t>(m.background_.height);
    w.put_string(std::string(m.background_.data.begin(), m.background_.data.end()));
    for (double v : {m.background_pose_.a, m.background_pose_.b, m.background_pose_.tx, m.background_pose_.ty})
      w.put<double>(v);
    w.put_matrix(Eigen::MatrixXd(m.background_landmarks_));
    w.put_matrix(Eigen::Map<const Eigen::VectorXd>(m.training_fit_psnr_.data(),
                                                   static_cast<Eigen::Index>(m.training_fit_psnr_.size())));
    m.voice_.write(w);
    const SsgpdmVlmm& core = *m.ssgpdm_;
    w.put<std::uint8_t>(core.switching == Switching::vlmm ? 0 : 1);
    w.put<std::uint8_t>(m.pose_normalise_);
    for (int v : {core.audio_context, core.label_context, core.label_step}) w.put<std::int32_t>(v);
    for (Eigen::Index v : {core.visual_params, core.audio_dims}) w.put<std::int64_t>(v);
    w.put_string(core.vlmm.to_json());
    put_method_data(w, f.train);
    put_method_data(w, f.validation);
    put_matrices(w, f.state_inputs);
    w.put<std::uint64_t>(f.subs.size());
    for (const auto& v : f.subs) {
      w.put<std::uint64_t>(v.size());
      for (const auto& s : v)
        for (std::size_t x : {s.sequence, s.start, s.end}) w.put<std::uint64_t>(x);
    }
    w.put<std::uint64_t>(f.todo.size());
    for (std::size_t s : f.todo) w.put<std::uint64_t>(s);
    for (std::uint64_t v : {f.sentences, f.utterances, f.frames, f.no_face}) w.put<std::uint64_t>(v);
    const DataCoverage& c = f.coverage;
    for (double v : {c.seconds, c.speech_seconds}) w.put<double>(v);
    for (std::uint64_t v : {c.phones, c.visemes}) w.put<std::uint64_t>(v);
    w.put<std::uint64_t>(c.phones_missing.size());
    for (const auto& p : c.phones_missing) w.put_string(p);
    w.put<std::uint64_t>(f.held_out.size());
    for (const auto& name : f.held_out) w.put_string(name);
    w.put<std::uint64_t>(f.files.size());
    for (const auto& file : f.files) {
      w.put_string(file.name);
      w.put<double>(file.seconds);
      w.put<double>(file.speech_seconds);
      w.put<double>(file.unmatched_seconds);
    }
    return w.bytes();
  }

  static Features read(const std::string& bytes) {
    BinaryReader r = reader_of(bytes, "features");
    Features f;
    TalkingHeadModel& m = f.base;
    r.matrix_into(m.audio_mean_);
    r.matrix_into(m.audio_sd_);
    m.visual_scale_ = r.real();
    r.matrix_into(m.mean_offset_);
    m.background_.width = r.get<std::int32_t>();
    m.background_.height = r.get<std::int32_t>();
    const std::string pixels = r.string();
    m.background_.data.assign(pixels.begin(), pixels.end());
    m.background_pose_ = {r.real(), r.real(), r.real(), r.real()};
    m.background_landmarks_ = r.matrix();
    const Eigen::MatrixXd psnr = r.matrix();
    m.training_fit_psnr_.assign(psnr.data(), psnr.data() + psnr.size());
    m.voice_ = VoiceProfile::read(r);
    SsgpdmVlmm& core = *m.ssgpdm_;
    core.switching = r.get<std::uint8_t>() == 0 ? Switching::vlmm : Switching::phoneme;
    m.pose_normalise_ = r.get<std::uint8_t>() != 0;
    for (int* v : {&core.audio_context, &core.label_context, &core.label_step}) *v = r.get<std::int32_t>();
    for (Eigen::Index* v : {&core.visual_params, &core.audio_dims}) *v = r.get<std::int64_t>();
    core.vlmm = Vlmm::from_json(r.string(), kOrigin);
    f.train = method_data(r);
    f.validation = method_data(r);
    f.state_inputs = matrices(r);
    f.subs.resize(r.count(1u << 24));
    for (auto& v : f.subs) {
      v.resize(r.count(1u << 28));
      for (auto& s : v) s = {r.get<std::uint64_t>(), r.get<std::uint64_t>(), r.get<std::uint64_t>()};
    }
    f.todo.resize(r.count(1u << 24));
    for (auto& s : f.todo) s = r.get<std::uint64_t>();
    f.sentences = r.get<std::uint64_t>();
    f.utterances = r.get<std::uint64_t>();
    f.frames = r.get<std::uint64_t>();
    f.no_face = r.get<std::uint64_t>();
    DataCoverage& c = f.coverage;
    c.seconds = r.real();
    c.speech_seconds = r.real();
    c.phones = r.get<std::uint64_t>();
    c.visemes = r.get<std::uint64_t>();
    c.phones_missing.resize(r.count(64));
    for (auto& p : c.phones_missing) p = r.string();
    f.held_out.resize(r.count(1u << 24));
    for (auto& name : f.held_out) name = r.string();
    f.files.resize(r.count(1u << 24));
    for (auto& file : f.files) {
      file.name = r.string();
      file.seconds = r.real();
      file.speech_seconds = r.real();
      file.unmatched_seconds = r.real();
    }
    return f;
  }
};

TaskGraph training_graph(const TrainingSource& source, const TrainOptions& options, const Cache& cache) {
  options.validate();
  TaskGraph g;
  const std::size_t nt = source.chunks(TrainingPart::train).size();
  const std::size_t nv = source.chunks(TrainingPart::validation).size();
  auto ids = [](const std::string& stage, TrainingPart part, std::size_t n) {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < n; ++k) out.push_back(chunk_id(stage, part, k));
    return out;
  };
  auto add_frontend = [&](TrainingPart part) {
    const auto plan = source.chunks(part);
    for (std::size_t k = 0; k < plan.size(); ++k)
      g.add({chunk_id("frontend", part, k), {}, [source, part, range = plan[k]](const TaskInputs&) {
               return serialise(source.prepare(part, range.first, range.second));
             }});
  };
  auto add_fits = [&](TrainingPart part) {
    const auto plan = source.chunks(part);
    const auto& seconds = source.seconds(part);
    for (std::size_t k = 0; k < plan.size(); ++k) {
      const std::string front = chunk_id("frontend", part, k);
      // A chunk that is one long take fits its blocks on every core (fit_sentences).
      const bool take =
          plan[k].second == plan[k].first + 1 && !seconds.empty() && training::is_long_take(seconds[plan[k].first]);
      g.add({chunk_id("fits", part, k), {"aam", front},
             [front, cache](const TaskInputs& in) {
               return TrainingSteps::fits(in.at("aam"), deserialise_prepared(in.at(front), kOrigin), cache);
             },
             /*wide=*/take});
    }
  };
  add_frontend(TrainingPart::train);
  g.add({"aam", ids("frontend", TrainingPart::train, nt),
         [options, nt](const TaskInputs& in) {
           return TrainingSteps::aam(prepared_part(in, TrainingPart::train, nt), options);
         },
         /*wide=*/true});
  add_frontend(TrainingPart::validation);
  add_fits(TrainingPart::train);
  add_fits(TrainingPart::validation);

  std::vector<std::string> feature_inputs{"aam"};
  for (const auto& stage : {"frontend", "fits"})
    for (auto part : {TrainingPart::train, TrainingPart::validation})
      for (const auto& id : ids(stage, part, part == TrainingPart::train ? nt : nv)) feature_inputs.push_back(id);
  g.add({"features", feature_inputs, [options, nt, nv](const TaskInputs& in) {
           return TrainingSteps::features(in.at("aam"), prepared_part(in, TrainingPart::train, nt),
                                          fits_of(chunk_inputs(in, "fits", TrainingPart::train, nt)),
                                          prepared_part(in, TrainingPart::validation, nv),
                                          fits_of(chunk_inputs(in, "fits", TrainingPart::validation, nv)), options);
         }});
  std::vector<std::string> model_inputs{"aam", "features"};
  for (const auto& t : method_types()) {
    if (!t.train || !options.methods.trains(t)) continue;
    const MethodType* row = &t;
    g.add({"method/" + t.name, {"features"}, [row, options](const TaskInputs& in) {
             return TrainingSteps::method(in.at("features"), *row, options);
           }});
    model_inputs.push_back("method/" + t.name);
  }
  for (std::size_t j = 0; j < training::kStateBuckets; ++j) {
    g.add({"states/" + std::to_string(j), {"features"}, [options, j](const TaskInputs& in) {
             return TrainingSteps::states(in.at("features"), options, j);
           }});
    model_inputs.push_back("states/" + std::to_string(j));
  }
  // Needed by no task here (by the scores): last in the graph's order, so any other ready
  // task runs first; with no inputs they are ready from the start.
  if (source.recognised)
    add_frontend(TrainingPart::recognised);
  g.add({"model", model_inputs, [options](const TaskInputs& in) {
           std::vector<const std::string*> methods, buckets;
           for (const auto& t : method_types())
             if (t.train && options.methods.trains(t)) methods.push_back(&in.at("method/" + t.name));
           for (std::size_t j = 0; j < training::kStateBuckets; ++j) buckets.push_back(&in.at("states/" + std::to_string(j)));
           return TrainingSteps::model(in.at("aam"), in.at("features"), methods, buckets, options);
         }});
  return g;
}

TalkingHeadModel trained_model(const std::map<std::string, std::string>& results,
                               const std::vector<TaskTiming>& timings, TrainReport* report) {
  TalkingHeadModel m = TalkingHeadModel::read(results.at("model"), "trained model");
  if (report) {
    TrainingSteps::report(results, *report);
    report->tasks = timings;
    for (const auto& t : timings) {
      const std::string stage = t.id.substr(0, t.id.find('/'));
      if (stage == "aam" || stage == "fits") report->frontend_seconds += t.seconds;
      if (stage == "states") report->sgpdm_seconds += t.seconds;
      if (stage == "method") report->method_seconds.emplace_back(t.id.substr(7), t.seconds);
    }
    // In the registry's order, as the model holds them.
    std::vector<std::pair<std::string, double>> ordered;
    for (const auto& type : method_types())
      for (const auto& s : report->method_seconds)
        if (s.first == type.name) ordered.push_back(s);
    report->method_seconds = ordered;
  }
  return m;
}

}  // namespace talkhead
