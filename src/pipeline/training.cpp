#include "pipeline/training.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <utility>

#include "core/error.hpp"
#include "core/binary.hpp"
#include "core/text.hpp"
#include "corpus/corpus.hpp"
#include "corpus/inspect.hpp"
#include "eval/evaluate.hpp"
#include "frontend/utterances.hpp"
#include "media/media.hpp"
#include "model/training_graph.hpp"

namespace talkhead {

namespace {

// Sentences to score a method on, with their fits by the model's AAM.
struct ScoredPart {
  PreparedSplit split;
  std::vector<SentenceFit> fits;
};

// The utterances held out of the training takes, as the features task holds them out (cut by
// the labels and the jumps of the takes' fits, the graph's): with their aligned labels, and
// (when `recognised`) with their recognised ones cut at the same frames.
std::pair<ScoredPart, ScoredPart> held_out_utterances_of(const TaskInputs& in, std::size_t chunks, std::uint64_t seed,
                                                         bool recognised) {
  PreparedSplit aligned = prepared_part(in, TrainingPart::train, chunks);
  std::vector<SentenceFit> fits = fitted_part(in, TrainingPart::train, chunks);
  const UtteranceCuts cuts = utterance_cuts(aligned, &fits);
  cut_into_utterances(aligned, &fits, &cuts);
  ScoredPart held;
  held.split = hold_out_utterances(aligned, &fits, &held.fits, seed);
  if (!recognised) return {std::move(held), {}};
  PreparedSplit cut = prepared_part(in, TrainingPart::recognised, chunks);
  cut_into_utterances(cut, nullptr, &cuts);
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < held.split.sentences.size(); ++i) at[held.split.sentences[i].name] = i;
  ScoredPart out;
  for (std::size_t i = 0; i < cut.sentences.size(); ++i)
    if (const auto it = at.find(cut.sentences[i].name); it != at.end()) {
      out.split.sentences.push_back(std::move(cut.sentences[i]));
      out.split.media.push_back(cut.media[i]);
      out.fits.push_back(held.fits[it->second]);
    }
  return {std::move(held), std::move(out)};
}

// What scores a method: validation sentences, or utterances held out of the training takes.
struct ScoringInputs {
  std::size_t chunks = 0;
  bool recognised = false;
  bool utterances = false;  // held out of the training takes (chunks: the training part's)
  std::uint64_t seed = 1;
};

// Scores of one method: with aligned labels, then (when given) recognised ones.
std::string score_task(const TaskInputs& in, const std::string& method, const ScoringInputs& s, const Cache& cache) {
  const TalkingHeadModel model = TalkingHeadModel::read(in.at("model"), "trained model");
  BinaryWriter w;
  auto add = [&](const PreparedSplit& p, const std::vector<SentenceFit>* fits, LabelOrigin origin) {
    const Evaluation e = fits ? evaluate({&model}, p.sentences, p.media, {method}, SynthesisOptions{},
                                         std::vector<std::vector<SentenceFit>>{*fits})
                              : evaluate({&model}, p.sentences, p.media, {method}, SynthesisOptions{}, cache);
    const MethodSummary& m = e.methods.at(0);
    w.put<std::uint8_t>(origin == LabelOrigin::aligned ? 0 : 1);
    w.put<double>(m.acc);
    w.put<double>(m.amse);
    w.put<std::uint64_t>(m.sentences);
    for (double v : {m.lips.opening_cc, m.lips.opening_cc_speech, m.lips.width_cc, m.lips.lmd_px}) w.put<double>(v);
  };
  if (s.utterances) {
    const auto [aligned, recognised] = held_out_utterances_of(in, s.chunks, s.seed, s.recognised);
    if (aligned.split.sentences.empty()) return w.bytes();  // too few utterances: no scores
    add(aligned.split, &aligned.fits, LabelOrigin::aligned);
    if (!recognised.split.sentences.empty()) add(recognised.split, &recognised.fits, LabelOrigin::recognised);
    return w.bytes();
  }
  const PreparedSplit aligned = prepared_part(in, TrainingPart::validation, s.chunks);
  if (aligned.sentences.empty()) return w.bytes();  // every one left out: no scores, as without validation
  add(aligned, nullptr, LabelOrigin::aligned);
  if (s.recognised) {
    const PreparedSplit p = prepared_part(in, TrainingPart::recognised, s.chunks);
    if (p.media != aligned.media) throw InputError("validation split", "sentences differ between label kinds");
    add(p, nullptr, LabelOrigin::recognised);
  }
  return w.bytes();
}

// One scores/METHOD task per method the model will hold.
void add_scoring(TaskGraph& g, const TrainOptions& options, const ScoringInputs& s, const Cache& cache) {
  if (s.chunks == 0) return;
  const TrainingPart part = s.utterances ? TrainingPart::train : TrainingPart::validation;
  std::vector<std::string> inputs{"model"};
  for (std::size_t k = 0; k < s.chunks; ++k) {
    inputs.push_back(training::chunk_id("frontend", part, k));
    if (s.utterances) inputs.push_back(training::chunk_id("fits", part, k));
    if (s.recognised) inputs.push_back(training::chunk_id("frontend", TrainingPart::recognised, k));
  }
  for (const auto& method : training::methods_of(options))
    g.add({"scores/" + method, inputs,
           [method, s, cache](const TaskInputs& in) { return score_task(in, method, s, cache); }});
}

// Whether a file is longer than one utterance may be (frontend/utterances.hpp), so that it
// may be cut into several. Unreadable files count as short: training reports them.
bool has_long_file(const std::vector<SentenceFiles>& files) {
  for (const auto& r : inspect_corpus(files))
    if (r.problem.empty() && r.frames > kWholeUtteranceFrames) return true;
  return false;
}

// The held-out sentences of `train`, moved out of it.
std::vector<SentenceFiles> hold_out(std::vector<SentenceFiles>& train, std::uint64_t seed) {
  std::vector<std::string> names;
  for (const auto& s : train) names.push_back(s.name);
  const std::vector<std::size_t> held = held_out_validation(names, seed);
  std::vector<SentenceFiles> out, kept;
  for (std::size_t i = 0, h = 0; i < train.size(); ++i)
    if (h < held.size() && held[h] == i) {
      out.push_back(train[i]);
      ++h;
    } else {
      kept.push_back(train[i]);
    }
  train = std::move(kept);
  return out;
}

TalkingHeadModel run_training(const TaskGraph& graph, TrainReport* report,
                              const std::function<void(const std::string&)>& skipped = {}) {
  LocalRunOptions o;
  o.progress_label = "training";
  if (skipped)
    o.done = [&](const Task& t, const std::string& result) {
      for (const auto& s : skipped_by(t.id, result)) skipped(s);
    };
  const LocalRun run = run_locally(graph, o);
  TalkingHeadModel m = trained_model_of(run.results, run.timings, report);
  if (report) report->seconds = run.seconds;
  return m;
}

}  // namespace

TalkingHeadModel train_model(const PreparedSplit& train, const TrainOptions& options, const Cache& cache,
                             TrainReport* report, const PreparedSplit& validation, const PreparedSplit& recognised) {
  if (!recognised.sentences.empty() && recognised.media != validation.media)
    throw std::invalid_argument("train_model: validation and recognised sentences differ");
  if (utterance_count(train.sentences) < 2) throw InputError("training data", kTooFewUtterances);
  const TrainingSource source = TrainingSource::of(train, validation, recognised);
  TaskGraph graph = talkhead::training_graph(source, options, cache);
  add_scoring(graph, options, {source.chunks(TrainingPart::validation).size(), !recognised.sentences.empty()}, cache);
  return run_training(graph, report);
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
          {"schedule", nn::schedule_name(n.schedule)},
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
          {"prototypes",
           {{"per_phone", o.prototypes.per_phone}, {"silence", o.prototypes.silence}, {"seed", o.prototypes.seed}}},
          {"networks", m.networks},
          {"dnn_window", network_json(m.phone_network)},
          {"dnn_window_phones_with_audio", m.phone_network_audio},
          {"dnn_window_audio", network_json(m.audio_network)},
          {"dnn_stream", m.stream_network_on ? network_json(m.stream_network) : nlohmann::json()},
          {"dnn_conv",
           {{"channels", m.conv_network.channels}, {"depth", m.conv_network.depth},
            {"dropout", m.conv_network.dropout}, {"learning_rate", m.conv_network.learning_rate},
            {"batch", m.conv_network.batch}, {"max_epochs", m.conv_network.max_epochs},
            {"patience", m.conv_network.patience}, {"seed", m.conv_network.seed}}},
          {"phones_network", m.phones_network_on},
          {"stream_lookahead", m.stream_lookahead},
          {"network_coefficients", m.network_coefficients},
          {"voice_shifts", [&] {
             std::vector<std::string> v;
             for (const auto& s : m.voice_shifts) v.push_back(s.text());
             return v;
           }()},
          {"sgpdm_sparse", m.sparse_sgpdm_on},
          {"methods", m.only}};
}

namespace {

// The corpus folder a take's labels are kept in: beside it, or above its video/ (audio/, wav/).
std::filesystem::path labels_root(const std::filesystem::path& media) {
  const auto parent = media.parent_path().empty() ? std::filesystem::path(".") : media.parent_path();
  const auto folder = parent.filename().string();
  return folder == "video" || folder == "audio" || folder == "wav" ? parent.parent_path() : parent;
}

// `media`'s files as the corpus folder of its labels lists them; `scans` keeps each folder's
// scan, so that many takes in one folder read it once.
SentenceFiles take_files(const std::filesystem::path& media, std::map<std::filesystem::path, Corpus>& scans) {
  if (!std::filesystem::exists(media)) throw InputError(media.string(), "no such media file or corpus directory");
  if (!std::filesystem::is_regular_file(media)) throw InputError(media.string(), "not a media file");
  if (!is_media_extension(media.extension().string()))
    throw InputError(media.string(), "not a media file (give a video or audio file, or a corpus directory)");
  const auto root = labels_root(media);
  auto it = scans.find(root);
  if (it == scans.end()) it = scans.emplace(root, scan_corpus(root)).first;
  for (const auto& s : it->second.sentences)
    if (std::filesystem::equivalent(s.media, media)) return s;
  SentenceFiles s;  // a name the folder's scan gives to another file: the take alone
  s.name = media.stem().string();
  s.media = media;
  return s;
}

std::vector<SentenceFiles> sentences_of_files(const TrainRequest& request) {
  if (!request.transcripts.empty() && request.transcripts.size() != request.files.size())
    throw InputError("transcripts", std::to_string(request.transcripts.size()) + " transcripts for " +
                                        std::to_string(request.files.size()) + " takes (give one per take, in order)");
  std::vector<SentenceFiles> out;
  std::set<std::string> names;
  std::map<std::filesystem::path, Corpus> scans;
  for (std::size_t i = 0; i < request.files.size(); ++i) {
    SentenceFiles s = take_files(request.files[i], scans);
    if (!names.insert(s.name).second)
      throw InputError(request.files[i].string(), "a second take named " + s.name + " (takes are named by their stems)");
    if (!request.transcripts.empty()) {
      if (!std::filesystem::is_regular_file(request.transcripts[i]))
        throw InputError(request.transcripts[i].string(), "no such transcript file");
      s.transcript = request.transcripts[i];
      s.align = s.lab = s.textgrid = std::nullopt;  // the transcript given is the one used
    }
    out.push_back(std::move(s));
  }
  return out;
}

// What the sentences' media headers state of their length: for cutting the work into tasks
// only, so an unreadable file counts 0 here and is reported by the front end, as before.
std::vector<double> stated_seconds_of(const std::vector<SentenceFiles>& sentences) {
  std::vector<double> out;
  for (const auto& s : sentences) {
    try {
      out.push_back(stated_media_seconds(s.media));
    } catch (const InputError&) {
      out.push_back(0);
    }
  }
  return out;
}

}  // namespace

std::vector<SentenceFiles> training_sentences(const TrainRequest& request) {
  if (!request.files.empty()) return sentences_of_files(request);
  const Corpus corpus = scan_corpus(request.corpus);
  auto s = request.split.empty() ? corpus.sentences : read_split(request.split, corpus);
  if (s.empty()) throw InputError(request.corpus.string(), "no sentences");
  return s;
}

TaskGraph training_graph(const TrainRequest& request, const Cache& cache) {
  TrainOptions options = resolved_train_options(request);
  auto parts = std::make_shared<std::array<std::vector<SentenceFiles>, 3>>();
  (*parts)[0] = training_sentences(request);
  if (!request.validation.empty()) {
    if (request.corpus.empty())
      throw InputError(request.validation.string(), "a validation split needs the corpus it names (train CORPUS)");
    (*parts)[1] = read_split(request.validation, scan_corpus(request.corpus));
  } else if (request.hold_out) {
    (*parts)[1] = hold_out((*parts)[0], options.seed);
    // Too few files to hold any out: utterances cut from them instead, when some file is long
    // enough to be cut (otherwise each is one utterance, and there are too few of those too).
    options.hold_out_utterances = (*parts)[1].empty() && has_long_file((*parts)[0]);
  }
  (*parts)[2] = options.hold_out_utterances ? (*parts)[0] : (*parts)[1];
  for (auto& s : (*parts)[2]) s.lab = s.textgrid = s.align = s.transcript = std::nullopt;  // recognised
  TrainingSource source;
  source.train = (*parts)[0].size();
  source.validation = (*parts)[1].size();
  source.recognised = source.validation > 0 || options.hold_out_utterances;
  source.recognised_of_train = options.hold_out_utterances;
  source.train_seconds = stated_seconds_of((*parts)[0]);
  source.validation_seconds = stated_seconds_of((*parts)[1]);
  FrontEndOptions train_frontend = request.frontend;  // the training sentences' other voices too
  // Only some methods learn from other voices: without one of them, none are made.
  const auto& rows = method_types();
  if (std::any_of(rows.begin(), rows.end(),
                  [&](const MethodType& r) { return r.learns_other_voices && options.methods.trains(r); }))
    train_frontend.voice_shifts = options.methods.voice_shifts;
  train_frontend.voice_seed = options.seed;
  source.prepare = [parts, frontend = request.frontend, train_frontend, cache, skip_bad = request.skip_bad](
                       TrainingPart part, std::size_t first, std::size_t last) {
    const auto& all = (*parts)[static_cast<std::size_t>(part)];
    const std::vector<SentenceFiles> chunk(all.begin() + first, all.begin() + last);
    PrepareReport report = prepare(chunk, part == TrainingPart::train ? train_frontend : frontend, cache, skip_bad);
    std::map<std::string, std::size_t> at;
    for (std::size_t i = first; i < last; ++i) at[all[i].name] = i;
    PreparedSplit p;
    p.skipped = std::move(report.skipped);
    for (auto& d : report.sentences) {
      const std::size_t i = at.at(d.name);
      p.media.push_back(all[i].media);
      p.positions.push_back(i);
      p.sentences.push_back(std::move(d));
    }
    return p;
  };
  TaskGraph g = talkhead::training_graph(source, options, cache);
  ScoringInputs scoring{source.chunks(TrainingPart::validation).size(), source.recognised, false, options.seed};
  if (options.hold_out_utterances) scoring = {source.chunks(TrainingPart::train).size(), true, true, options.seed};
  add_scoring(g, options, scoring, cache);
  return g;
}

TalkingHeadModel trained_model_of(const std::map<std::string, std::string>& results,
                                  const std::vector<TaskTiming>& timings, TrainReport* report) {
  TalkingHeadModel m = trained_model(results, timings, report);
  std::vector<MethodScore> aligned, recognised;
  for (const auto& method : m.methods()) {
    const auto it = results.find("scores/" + method);
    if (it == results.end()) continue;
    BinaryReader r(it->second, 0, it->second.size(), "training task", "scores");
    while (!r.at_end()) {
      MethodScore s;
      s.method = method;
      s.labels = r.get<std::uint8_t>() == 0 ? LabelOrigin::aligned : LabelOrigin::recognised;
      s.acc = r.get<double>();
      s.amse = r.get<double>();
      s.sentences = r.get<std::uint64_t>();
      for (double* v : {&s.lips.opening_cc, &s.lips.opening_cc_speech, &s.lips.width_cc, &s.lips.lmd_px})
        *v = r.get<double>();
      (s.labels == LabelOrigin::aligned ? aligned : recognised).push_back(s);
    }
  }
  aligned.insert(aligned.end(), recognised.begin(), recognised.end());
  if (!aligned.empty()) m.set_method_scores(std::move(aligned));
  if (report)
    for (const auto& t : timings)
      if (t.id.rfind("scores/", 0) == 0) report->scoring_seconds += t.seconds;
  return m;
}

std::vector<std::string> skipped_by(const std::string& task, const std::string& result) {
  if (task.rfind("frontend/", 0) != 0) return {};
  return deserialise_prepared(result, task).skipped;
}

std::vector<std::size_t> held_out_validation(const std::vector<std::string>& names, std::uint64_t seed) {
  return held_out_indices(names, seed);
}

std::vector<std::string> held_out_sentences(const TrainRequest& request) {
  if (!request.validation.empty() || !request.hold_out) return {};
  const auto train = training_sentences(request);
  std::vector<std::string> names;
  for (const auto& s : train) names.push_back(s.name);
  std::vector<std::string> out;
  for (std::size_t i : held_out_validation(names, resolved_train_options(request).seed)) out.push_back(names[i]);
  return out;
}

TalkingHeadModel train_from_corpus(const TrainRequest& request, const Cache& cache, TrainReport* report) {
  const std::vector<std::string> held_out = held_out_sentences(request);
  TalkingHeadModel m = run_training(training_graph(request, cache), report, request.skipped);
  if (report && !held_out.empty()) report->held_out = held_out;  // else: utterances, if any
  return m;
}

}  // namespace talkhead
