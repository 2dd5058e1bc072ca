// talkhead train | synth | eval
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/json_output.hpp"
#include "cli/frontend_options.hpp"
#include "cli/model_tables.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include <talkhead/talkhead.hpp>

namespace talkhead::cli {
namespace {

struct TrainCommand {
  std::string output, switching = "vlmm", state_report, points = "lower-face";
  std::string split, validation, methods;
  std::vector<std::string> inputs, transcripts;  // a corpus directory, or media files
  TrainRequest request;
  bool print_options = false, json = false, no_validation = false;
  CLI::Option* methods_option = nullptr;  // given, even empty
  FrontEndArgs frontend;
};

// One line per trained state model: how much data it had and how its optimiser ended.
void write_state_report(const std::string& path, const TalkingHeadModel& model, const TrainReport& report) {
  std::ostringstream out;
  out << "state\tcontext\tframes\tsequences\titerations\tevaluations\tconverged\tinitial_objective\tfinal_objective\n";
  out << std::setprecision(10);
  for (const auto& s : report.state_models)
    out << s.state << '\t' << model.vlmm().context_text(s.state) << '\t' << s.frames << '\t' << s.sequences << '\t'
        << s.iterations << '\t' << s.evaluations << '\t' << (s.converged ? 1 : 0) << '\t' << s.initial_objective
        << '\t' << s.final_objective << '\n';
  write_file_atomic(path, out.str());
}

// --methods: names or aliases, as the registry's names. It names what is trained, so the flags
// that switch methods on or off may not be given with it.
void set_methods(const TrainCommand& c, TrainOptions& o) {
  const MethodOptions& m = o.methods;
  if (!m.networks || !m.stream_network_on || !m.phones_network_on || m.sparse_sgpdm_on)
    throw UsageError(
        "--methods names what is trained: give it without --no-networks, --no-stream-network, --no-phones-network or "
        "--sparse-sgpdm");
  const std::string switching = o.switching == Switching::vlmm ? "vlmm" : "phoneme";
  for (const auto& part : split(c.methods, ',')) {
    const std::string name = trim(part);
    const MethodType* t = find_method_type(name);
    if (!t) throw UsageError("--methods: no method is called '" + name + "'; methods: " + method_type_list());
    if (t->state_models && name == t->name && name.find("-" + switching + "-") == std::string::npos)
      throw UsageError("--methods: " + name + " is not trained with --switching " + switching);
    o.methods.only.push_back(t->name);
  }
  if (o.methods.only.empty()) throw UsageError("--methods names no method");
}

// Minutes of speech and what it covers; a warning when it is too little.
void print_coverage(const DataCoverage& c, const std::vector<FileSpeech>& files) {
  std::cerr << "train: " << coverage_line(c) << "\n";
  for (const auto& f : files)
    if (const auto w = file_speech_warning(f); !w.empty()) std::cerr << "train: warning: " << w << "\n";
  if (const auto w = coverage_warning(c); !w.empty()) std::cerr << "train: warning: " << w << "\n";
}

// One corpus directory, or takes: media files with, optionally, one transcript file each.
void set_inputs(const TrainCommand& c, TrainRequest& r) {
  if (c.inputs.size() == 1 && std::filesystem::is_directory(c.inputs[0])) {
    if (!c.transcripts.empty()) throw UsageError("--transcript-file goes with media files, not a corpus directory");
    r.corpus = c.inputs[0];
    return;
  }
  if (!c.split.empty() || !c.validation.empty())
    throw UsageError("--split and --validation name sentences of a corpus directory, not of media files");
  for (const auto& f : c.inputs) {
    if (std::filesystem::is_directory(f)) throw UsageError("give one corpus directory, or media files: " + f + " is a directory");
    r.files.emplace_back(f);
  }
  r.transcripts.assign(c.transcripts.begin(), c.transcripts.end());
}

int run_train(TrainCommand& c) {
  TrainRequest& r = c.request;
  if (c.switching == "phoneme") r.options.switching = Switching::phoneme;
  else if (c.switching != "vlmm") throw UsageError("--switching must be vlmm or phoneme");
  // After --switching (an SSGPDM name must be of its kind), before the paper's configuration.
  set_inputs(c, r);
  r.split = c.split;
  r.validation = c.validation;
  r.hold_out = !c.no_validation;
  r.frontend = c.frontend.options();
  r.skip_bad = c.frontend.skip_bad;
  r.skipped = [](const std::string& s) { std::cerr << "talkhead: skipped: " << s << "\n"; };
  if (c.methods_option && c.methods_option->count()) set_methods(c, r.options);
  TrainOptions resolved;
  check_options([&] {
    r.options.aam.points = PointSet::parse(c.points);
    resolved = resolved_train_options(r);
  });
  if (c.print_options) {
    print_json(train_options_json(resolved));
    return 0;
  }
  if (c.output.empty()) throw UsageError("train: -o/--output is required");
  TrainReport report;
  auto model = train_from_corpus(r, c.frontend.cache(), &report);
  model.save(c.output);
  if (!report.held_out.empty() && report.held_out_utterances)
    std::cerr << "train: validation: " << report.held_out.size() << " of the " << report.held_out.size() + report.utterances
              << " utterances of the takes held out (by name and --seed; --validation FILE chooses sentences, "
                 "--no-validation none)\n";
  else if (!report.held_out.empty())
    std::cerr << "train: validation: " << report.held_out.size() << " of the " << report.held_out.size() + report.sentences
              << " sentences held out (by name and --seed; --validation FILE chooses them, --no-validation none)\n";
  else if (r.validation.empty() && r.hold_out)
    std::cerr << "train: no validation: fewer than " << kMinSentencesToHoldOut
              << " sentences or utterances to hold any out (give --validation FILE)\n";
  if (!c.state_report.empty()) write_state_report(c.state_report, model, report);
  std::cerr << "train: " << report.sentences << " sentences"
            << (report.utterances != report.sentences ? " (" + std::to_string(report.utterances) + " utterances)" : "")
            << ", " << report.frames << " frames, " << report.states
            << " states ("
            << (model.has_state_models() ? std::to_string(report.trained) + " trained, " +
                                               std::to_string(report.fallen_back) + " use a suffix state's model"
                                         : std::string("no state models: --methods names no SSGPDM method"))
            << "), " << model.aam().params() << " AAM parameters, methods";
  for (const auto& b : model.trained_methods()) std::cerr << " " << b->name() << " (" << b->settings() << ")";
  std::cerr << std::fixed << std::setprecision(1) << "; " << report.seconds << " s (AAM and fits "
            << report.frontend_seconds << " s, SGPDMs " << report.sgpdm_seconds << " s";
  for (const auto& [name, sec] : report.method_seconds) std::cerr << ", " << name << " " << sec << " s";
  if (report.scoring_seconds > 0) std::cerr << ", validation scores " << report.scoring_seconds << " s";
  std::cerr << ") -> " << c.output << "\n";
  print_coverage(report.coverage, report.files);
  print_method_scores(std::cerr, model);
  if (c.json) {
    nlohmann::json j = training_json(report, model);
    j["model"] = c.output;
    print_json(j);
  }
  return 0;
}

struct MethodsCommand {
  std::string model;
  bool json = false;
};

int run_methods(const MethodsCommand& c) {
  if (c.model.empty()) {  // the registry: every method any model can hold
    if (c.json) {
      print_json(method_types_json());
      return 0;
    }
    for (const auto& t : method_types()) {
      std::string aliases;
      for (const auto& a : t.aliases) aliases += (aliases.empty() ? " (also " : ", ") + a;
      std::cout << fmt::format("{:<24}{}{}\n", t.name, t.summary, aliases.empty() ? "" : aliases + ")");
    }
    return 0;
  }
  TalkingHeadModel model = TalkingHeadModel::load(c.model);
  if (!c.json) {
    for (const auto& m : model.methods()) std::cout << m << "\n";
    print_method_scores(std::cout, model);
    return 0;
  }
  nlohmann::json j = methods_json(model);
  j["model"] = c.model;
  print_json(j);
  return 0;
}

struct SynthCommand {
  std::string model, media, output, method, exports, batch, shard;
  ExportOptions export_options;
  bool no_smoothness = false;
  bool strict_face = false;
  std::string frequency_warp = "1";
  LabelArgs labels;
  SynthesisOptions options;
  FrontEndArgs frontend;
};

// One line into `out`: the summary JSON, warnings on stderr.
nlohmann::json synth_line(const Animator& animator, const std::filesystem::path& media, const LabelSource& labels,
                          const SynthRequest& request, const std::filesystem::path& out) {
  const DirectorySynthesis d = synthesize_to_directory(animator, media, labels, request, out);
  for (const auto& w : d.warnings)  // the media policy's were logged as they were found
    if (std::find(d.summary.warnings.begin(), d.summary.warnings.end(), w) == d.summary.warnings.end())
      std::cerr << "talkhead: warning: " << w << "\n";
  return synthesis_json(d, out);
}

// --batch: every line into OUTDIR/NAME/, one line per thread; a failed line is reported and
// the others go on; exit 1 at the end if any failed.
int run_batch_list(const Animator& animator, const SynthRequest& request, const SynthCommand& c,
                   const Shard& shard) {
  const auto lines = lines_of_shard(read_batch(c.batch), shard);
  std::vector<nlohmann::json> summaries(lines.size());
  const auto errors = run_batch(lines, [&](const BatchLine& line) {
    summaries[&line - lines.data()] =
        synth_line(animator, line.media, line.labels, request, std::filesystem::path(c.output) / line.name);
  });
  nlohmann::json out = {{"lines", nlohmann::json::array()}, {"failed", 0}};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    nlohmann::json j = {{"name", lines[i].name}, {"media", lines[i].media.string()}};
    if (errors[i].empty()) {
      j["ok"] = true;
      j.update(summaries[i]);
    } else {
      std::cerr << "talkhead: error: " << errors[i] << "\n";
      j["ok"] = false;
      j["error"] = errors[i];
      out["failed"] = out["failed"].get<int>() + 1;
    }
    out["lines"].push_back(j);
  }
  print_json(out);
  return out["failed"].get<int>() ? 1 : 0;
}

int run_synth(const SynthCommand& c) {
  if (c.batch.empty() == c.media.empty()) throw UsageError("give either MEDIA or --batch LIST");
  if (!c.shard.empty() && c.batch.empty()) throw UsageError("--shard takes part of a --batch list");
  if (!c.batch.empty() && c.labels.source(false).kind != LabelSource::Kind::recognize)
    throw UsageError("--batch takes its labels from the list (a transcript per line, or a label file beside the media)");
  const LabelSource labels = c.labels.source(false);  // two label sources: a usage error, before any work
  SynthRequest request;
  request.method = c.method;
  request.synthesis = c.options;
  request.synthesis.smoothness = !c.no_smoothness;
  request.strict_face = c.strict_face;
  request.frontend = c.frontend.options();
  request.exports = c.export_options;
  if (c.frequency_warp == "auto") {
    request.choose_frequency_warp = true;
  } else {
    const std::optional<double> warp = parse_double(c.frequency_warp);
    if (!warp || !(*warp >= kMinAlignWarp && *warp <= kMaxAlignWarp))
      throw UsageError("--frequency-warp: '" + c.frequency_warp + "' is neither auto nor a number from 0.5 to 2");
    request.frontend.labeler.aligner.frequency_warp = *warp;
  }
  Shard shard;
  check_options([&] {
    if (!c.shard.empty()) shard = Shard::parse(c.shard);
    request.synthesis.validate();
    if (!c.exports.empty()) request.exports.names = parse_exports(c.exports);
    request.exports.validate();
  });
  // A name no method of the registry has is a usage error, found before the model is read.
  if (!c.method.empty() && !find_method_type(c.method))
    throw UsageError("--method: no method is called '" + c.method + "'; methods: " + method_type_list());
  const Animator animator = Animator::load(c.model, request.frontend);
  if (!c.method.empty() && !animator.model().find_method(c.method)) {
    std::string held;
    for (const auto& m : animator.methods()) held += " " + m;
    throw UsageError("--method: " + c.model + " has no method '" + c.method + "'; it has" + held);
  }
  if (!c.batch.empty()) return run_batch_list(animator, request, c, shard);
  print_json(synth_line(animator, c.media, labels, request, c.output));
  return 0;
}

}  // namespace

std::string coverage_line(const DataCoverage& c) {
  std::string line = fmt::format("{:.1f} minutes of speech in {:.1f} minutes; {} of 39 phones, {} of 12 visemes",
                                 c.speech_seconds / 60, c.seconds / 60, c.phones, c.visemes);
  if (!c.phones_missing.empty()) {
    line += " (never spoken:";
    for (const auto& p : c.phones_missing) line += " " + p;
    line += ")";
  }
  return line;
}

void print_method_scores(std::ostream& out, const TalkingHeadModel& model) {
  const auto& scores = model.method_scores();
  if (scores.empty()) {
    out << "no validation scores (trained without validation sentences): synth defaults to "
        << model.default_method(LabelOrigin::aligned)
        << "\n";
    return;
  }
  auto find = [&](const std::string& m, LabelOrigin o) -> const MethodScore* {
    for (const auto& s : scores)
      if (s.method == m && s.labels == o) return &s;
    return nullptr;
  };
  auto number = [](const MethodScore* s, double v, int decimals) -> std::string {
    return s && std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-";
  };
  out << fmt::format("{:<24}{:>10}{:>12}{:>11}{:>9}   (validation, {} sentences; lips: aligned, against dlib's tracks)\n",
                     "method", "ACC", "ACC recog", "open r sp", "LMD px", scores.front().sentences);
  for (const auto& m : model.methods()) {
    const MethodScore* a = find(m, LabelOrigin::aligned);
    const MethodScore* r = find(m, LabelOrigin::recognised);
    out << fmt::format("{:<24}{:>10}{:>12}{:>11}{:>9}\n", m, number(a, a ? a->acc : 0, 4), number(r, r ? r->acc : 0, 4),
                       number(a, a ? a->lips.opening_cc_speech : 0, 3), number(a, a ? a->lips.lmd_px : 0, 2));
  }
  out << "synth's default: " << model.default_method(LabelOrigin::aligned) << " with a transcript or alignment, "
      << model.default_method(LabelOrigin::recognised) << " with recognised phones";
  if (model.voice_profile().calibrated())
    out << "; " << model.default_method(LabelOrigin::aligned, true)
        << " with a transcript or alignment in a voice unlike the speaker's (voice ratio over "
        << fmt::format("{:.2f}", model.voice_profile().foreign_above()) << ")";
  out << "\n";
}

void print_evaluation(const Evaluation& e, bool recognised) {
  std::cout << e.sentences << " test sentences" << (recognised ? " (labels by phone recognition)" : "") << "\n";
  std::cout << std::left << std::setw(26) << "method" << std::right << std::setw(22) << "AMSE" << std::setw(20)
            << "ACC" << std::setw(9) << "NMSE" << std::setw(11) << "lip px" << std::setw(9) << "LMD px" << std::setw(9)
            << "open r" << std::setw(11) << "open r sp" << std::setw(9) << "width r" << "\n";
  auto lip = [](double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-"; };
  std::cout << std::fixed;
  for (const auto& m : e.methods)
    std::cout << std::left << std::setw(26) << m.name << std::right << std::setprecision(5) << std::setw(10) << m.amse
              << " +- " << std::setw(8) << m.amse_sd << std::setprecision(4) << std::setw(9) << m.acc << " +- "
              << std::setw(7) << m.acc_sd << std::setw(9) << m.nmse << std::setprecision(2) << std::setw(11)
              << m.lip_rmse_px << std::setw(9) << lip(m.lips.lmd_px, 2) << std::setw(9) << lip(m.lips.opening_cc, 3)
              << std::setw(11) << lip(m.lips.opening_cc_speech, 3) << std::setw(9) << lip(m.lips.width_cc, 3) << "\n";
}

namespace {

struct EvalCommand {
  std::vector<std::string> models, merge;
  std::string corpus, split, methods, shard;
  bool json = false, recognize = false, no_smoothness = false;
  SynthesisOptions options;
  FrontEndArgs frontend;
};

// --merge: the evaluations of a split's shards as the table of one run.
int run_eval_merge(const EvalCommand& c) {
  std::vector<std::pair<std::string, nlohmann::json>> files;
  for (const auto& f : c.merge) {
    std::ifstream in(f);
    if (!in) throw InputError(f, "cannot be read");
    auto j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) throw InputError(f, "is not JSON");
    files.emplace_back(f, std::move(j));
  }
  const MergedEvaluation m = merge_evaluations(files);
  if (c.json) {
    print_json(evaluation_json(m.evaluation, m.labels, m.names, m.positions));
    return 0;
  }
  print_evaluation(m.evaluation, m.labels == LabelOrigin::recognised);
  return 0;
}

int run_eval(const EvalCommand& c) {
  if (!c.merge.empty()) {
    if (!c.models.empty() || !c.corpus.empty() || !c.shard.empty() || !c.split.empty() || !c.methods.empty() ||
        c.recognize)
      throw UsageError("--merge takes evaluation files alone (no --model, CORPUS, --split, --shard, --methods or --recognize)");
    return run_eval_merge(c);
  }
  if (c.models.empty() || c.corpus.empty()) throw UsageError("give --model M and CORPUS (or --merge FILES)");
  Shard shard;
  check_options([&] {
    c.options.validate();
    if (!c.shard.empty()) shard = Shard::parse(c.shard);
  });
  if (!c.methods.empty())
    for (auto& m : split(c.methods, ','))
      if (!find_method_type(trim(m)))
        throw UsageError("--methods: no method is called '" + trim(m) + "'; methods: " + method_type_list());
  std::vector<TalkingHeadModel> loaded;
  for (const auto& m : c.models) loaded.push_back(TalkingHeadModel::load(m));
  std::vector<const TalkingHeadModel*> models;
  for (const auto& m : loaded) models.push_back(&m);
  auto data = prepare_corpus(c.corpus, c.split, c.frontend, c.recognize, shard);
  SynthesisOptions o = c.options;
  o.smoothness = !c.no_smoothness;
  std::vector<std::string> methods;
  if (!c.methods.empty())
    for (auto& m : split(c.methods, ',')) methods.push_back(trim(m));
  const LabelOrigin labels = c.recognize ? LabelOrigin::recognised : LabelOrigin::aligned;
  if (c.json) {
    print_json(evaluate_split_json(models, data, methods, o, c.frontend.cache(), labels, c.corpus, c.split, shard));
    return 0;
  }
  const Evaluation e = data.sentences.empty()
                           ? Evaluation{}
                           : evaluate(models, data.sentences, data.media, methods, o, c.frontend.cache());
  print_evaluation(e, c.recognize);
  return 0;
}

// The SSGPDM's synthesis settings, shared by synth and eval.
void add_synthesis_options(CLI::App* cmd, SynthesisOptions& o, bool& no_smoothness) {
  cmd->add_option("--lowpass", o.lowpass_hz, "Zero-phase low-pass cutoff in Hz (0 = off)")->capture_default_str();
  cmd->add_flag("--no-smoothness", no_smoothness, "Drop the smoothness term across state switches");
  cmd->add_flag("--first-point-prior", o.first_point_prior,
                "Eq. 12's prior on each state run's first latent point (SSGPDM methods)");
  cmd->add_option("--iterations", o.iterations, "Optimiser iterations per run (0 = the model's)")
      ->capture_default_str();
}

void add_methods_command(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<MethodsCommand>();
  auto* cmd = app.add_subcommand("methods",
                                 "The synthesis methods a model holds, with their validation scores (no --model: "
                                 "every method talkhead has)");
  cmd->add_option("--model", c->model, "Model file from 'talkhead train'");
  cmd->add_flag("--json", c->json, "Print JSON");
  actions.push_back({cmd, [c] { return run_methods(*c); }});
}

void add_network_options(CLI::App* train, MethodOptions& b) {
  auto& o = b.phone_network;
  train->add_flag("!--no-networks", b.networks, "Skip the sliding-window networks (dnn-window, dnn-window-audio, dnn-stream)");
  train->add_option("--dnn-context", o.input_context, "dnn-window input: phone frames t-K..t+K")->capture_default_str();
  train->add_flag("!--dnn-phones-only", b.phone_network_audio, "dnn-window sees the phones alone, not the MFCC too");
  train->add_option("--dnn-coefficients", b.network_coefficients,
                    "The networks read each frame's first N MFCC coefficients (0: all 20); the higher ones "
                    "resolve the voice's pitch")
      ->capture_default_str();
  train->add_option("--dnn-audio-context", b.audio_network.input_context,
                    "dnn-window-audio input: MFCC frames t-K..t+K")
      ->capture_default_str();
  train->add_option("--dnn-output-context", o.output_context, "Networks predict frames t-M..t+M, averaged")
      ->capture_default_str();
  train->add_option("--dnn-hidden", o.hidden, "Units per hidden layer")->capture_default_str();
  train->add_option("--dnn-depth", o.depth, "Hidden layers (1..4)")->capture_default_str();
  train->add_option("--dnn-dropout", o.dropout, "Dropout rate after each hidden layer")->capture_default_str();
  train->add_option("--dnn-learning-rate", o.learning_rate, "Adam's step size")->capture_default_str();
  const std::map<std::string, nn::LearningRateSchedule> schedules{{"constant", nn::LearningRateSchedule::constant},
                                                                  {"cosine", nn::LearningRateSchedule::cosine}};
  train->add_option("--dnn-schedule", o.schedule, "Learning rate over the epochs: constant, or cosine (down to 0 at --dnn-epochs)")
      ->transform(CLI::CheckedTransformer(schedules))
      ->default_str(nn::schedule_name(o.schedule));
  train->add_option("--dnn-weight-decay", o.weight_decay, "Adam's weight decay")->capture_default_str();
  train->add_option("--dnn-batch", o.batch, "Mini-batch frames")->capture_default_str();
  train->add_option("--dnn-epochs", o.max_epochs, "Most epochs")->capture_default_str();
  train->add_option("--dnn-patience", o.patience, "Epochs without a better validation error before stopping")
      ->capture_default_str();
  train->add_option_function<std::vector<std::string>>(
          "--dnn-voices",
          [&b](const std::vector<std::string>& v) {
            b.voice_shifts.clear();
            try {
              for (const auto& s : v) b.voice_shifts.push_back(VoiceShift::parse(s));
            } catch (const InputError& e) {
              throw CLI::ValidationError("--dnn-voices", e.problem());  // a usage error: exit 2
            }
          },
          "The networks also learn each utterance in one of these voices of the speaker: PITCH:FORMANTS "
          "in semitones from the original voice (e.g. 7:3,-3:-2)")
      ->delimiter(',');
  auto& c = b.conv_network;
  train->add_option("--conv-channels", c.channels, "dnn-conv: filters per hidden layer")->capture_default_str();
  train->add_option("--conv-depth", c.depth, "dnn-conv: hidden convolution layers (1..6)")->capture_default_str();
  train->add_option("--conv-dropout", c.dropout, "dnn-conv: dropout rate after each hidden layer")->capture_default_str();
  train->add_option("--conv-batch", c.batch, "dnn-conv: utterances per step")->capture_default_str();
  train->add_option("--conv-epochs", c.max_epochs, "dnn-conv: most epochs")->capture_default_str();
  train->add_flag("!--no-stream-network", b.stream_network_on, "Skip dnn-stream, the network for live audio");
  train->add_flag("!--no-phones-network", b.phones_network_on,
                  "Skip dnn-window-phones, the network from the phones alone that synth chooses for a voice far "
                  "from the speaker's (another person, text-to-speech)");
  train->add_option("--stream-context", b.stream_network.input_context,
                    "dnn-stream: half-width K of its MFCC window (2K - look-ahead past frames)")
      ->capture_default_str();
  train->add_option("--stream-lookahead", b.stream_lookahead, "dnn-stream: frames of future audio it may see")
      ->capture_default_str();
  train->add_option("--stream-hidden", b.stream_network.hidden, "dnn-stream: units per hidden layer")
      ->capture_default_str();
  train->add_option("--stream-depth", b.stream_network.depth, "dnn-stream: hidden layers")->capture_default_str();
}

void add_sparse_options(CLI::App* train, MethodOptions& b) {
  auto& o = b.sparse_sgpdm;
  train->add_flag("--sparse-sgpdm", b.sparse_sgpdm_on,
                  "Also train sgpdm-sparse, one whole-corpus SGPDM with inducing points");
  train->add_option("--sparse-inducing", o.inducing, "sgpdm-sparse: inducing points")->capture_default_str();
  train->add_option("--sparse-latent-dim", o.latent_dim, "sgpdm-sparse: latent dimension")->capture_default_str();
  train->add_option("--sparse-iterations", o.iterations, "sgpdm-sparse: training iterations")->capture_default_str();
  train->add_option("--sparse-inference-iterations", o.inference_iterations,
                    "sgpdm-sparse: sequence optimisation iterations per sentence")
      ->capture_default_str();
  train->add_option("--sparse-audio-context", o.audio_context, "sgpdm-sparse sees MFCC frames t-K..t+K")
      ->capture_default_str();
  train->add_option("--sparse-label-context", o.label_context,
                    "sgpdm-sparse also sees the visemes of frames t-K..t+K (0: audio alone)")
      ->capture_default_str();
  train->add_option("--sparse-label-step", o.label_step, "Frames between its label context's samples")
      ->capture_default_str();
}

}  // namespace

void add_model_commands(CLI::App& app, Actions& actions) {
  auto t = std::make_shared<TrainCommand>();
  auto* train = app.add_subcommand("train", "Train a talking head (AAM, VLMM, one SGPDM per state) on a corpus");
  train->add_option("CORPUS|FILE", t->inputs,
                    "A corpus directory, or the media files (takes) to train on, each with its words in "
                    "txt/NAME.txt beside it or given by --transcript-file")
      ->required();
  train->add_option("--transcript-file", t->transcripts,
                    "With media files: one transcript (a text file of the words) per file, in their order")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  train->add_option("--split", t->split, "Training sentences (e.g. splits/train.txt)");
  auto* validation = train->add_option(
      "--validation", t->validation,
      "Sentences choosing the methods' settings and the default method (splits/validation.txt); without it, "
      "10 % of the training sentences are held out (when there are at least 20)");
  train->add_flag("--no-validation", t->no_validation,
                  "Hold nothing out: train on every sentence, store no validation scores (synth then defaults to the "
                  "paper's method)")
      ->excludes(validation);
  train->add_option("-o,--output", t->output, "Model file to write (required unless --print-options)");
  t->methods_option = train->add_option("--methods", t->methods,
                    "Train only these methods (comma list of names or aliases) and what they need; the SSGPDM's "
                    "state models only when one of its methods is named (default: every method)");
  train->add_flag("--json", t->json, "Also print a JSON report: each stage's and each method's seconds, the scores");
  train->add_flag("--print-options", t->print_options,
                  "Print the options training would run with (JSON: every network's settings) and exit");
  train->add_option("--switching", t->switching, "Switching states: vlmm, or phoneme (the paper's comparison)")
      ->capture_default_str();
  train->add_option("--max-frames", t->request.options.max_frames_per_state, "Frames per state model (cap)")
      ->capture_default_str();
  train->add_option("--min-frames", t->request.options.min_frames_per_state, "Frames a state needs for its own model")
      ->capture_default_str();
  train->add_option("--max-memory", t->request.options.vlmm.max_memory, "VLMM maximum memory")->capture_default_str();
  train->add_option("--threshold", t->request.options.vlmm.threshold, "VLMM pruning threshold")->capture_default_str();
  train->add_option("--latent-dim", t->request.options.sgpdm.latent_dim, "SGPDM latent dimension")->capture_default_str();
  train->add_option("--seed", t->request.options.seed, "Seed of the per-state sampling")->capture_default_str();
  train->add_option("--points", t->points, "The AAM's points: lower-face, all (68), or indices like 0-16,27-35,48-67")
      ->capture_default_str();
  train->add_option("--texture-scale", t->request.options.aam.texture_scale, "AAM reference frame size relative to the faces")
      ->capture_default_str();
  train->add_option("--prototypes-per-phone", t->request.options.prototypes.per_phone,
                    "AAM prototype frames drawn per phone (markup is automatic: hundreds are cheap)")
      ->capture_default_str();
  train->add_option("--prototypes-silence", t->request.options.prototypes.silence, "AAM prototype frames drawn from silence")
      ->capture_default_str();
  train->add_option("--prototype-seed", t->request.options.prototypes.seed, "Seed of the AAM prototype draw")
      ->capture_default_str();
  train->add_flag("!--no-pose-normalise", t->request.options.pose_normalise, "Keep per-sentence parameter means");
  train->add_option("--audio-context", t->request.options.audio_context,
                    "State models see MFCC frames t-K..t+K (0: one frame, as the paper)")
      ->capture_default_str();
  train->add_option("--label-context", t->request.options.label_context,
                    "State models also see the visemes of frames t-K..t+K (0: off, as the paper)")
      ->capture_default_str();
  train->add_option("--label-step", t->request.options.label_step, "Frames between the label context's samples")
      ->capture_default_str();
  train->add_option("--train-iterations", t->request.options.sgpdm.optimise.max_iterations,
                    "Optimiser iterations per state model")
      ->capture_default_str();
  train->add_option("--dynamics-snr", t->request.options.sgpdm.dynamics_snr,
                    "Signal : noise variance of the latent dynamics (the paper's 100:1)")
      ->capture_default_str();
  train->add_flag("--back-constraints", t->request.options.sgpdm.back_constraints,
                  "State models' latent points as a kernel regression of their audio (eq. 8)");
  train->add_option("--inducing", t->request.options.sgpdm.inducing,
                    "State models with more frames than this are sparse GPs with this many inducing points "
                    "(0: exact, as the paper; with --max-frames, all of a state's data)")
      ->capture_default_str();
  auto* paper = train->add_flag("--paper", t->request.paper,
                                "The paper's configuration of the SSGPDM-VLMM (SCG, 4+1 prototypes per phone/silence, "
                                "d = 6, SNR 100, one MFCC frame per state; docs/methods.md)");
  for (const char* name : {"--switching", "--latent-dim", "--dynamics-snr", "--back-constraints", "--inducing",
                           "--audio-context", "--label-context", "--label-step", "--prototypes-per-phone",
                           "--prototypes-silence"})
    paper->excludes(train->get_option(name));
  add_network_options(train, t->request.options.methods);
  add_sparse_options(train, t->request.options.methods);
  train->add_option("--state-report", t->state_report,
                    "TSV of every state model: frames, optimiser iterations, convergence, objective");
  t->frontend.add_to(train);
  actions.push_back({train, [t] { return run_train(*t); }});

  add_methods_command(app, actions);

  auto s = std::make_shared<SynthCommand>();
  auto* synth = app.add_subcommand("synth", "Animate the trained face for new speech");
  synth->add_option("--model", s->model, "Model file from 'talkhead train'")->required();
  synth->add_option("MEDIA", s->media, "Audio or video file of the speech");
  synth->add_option("--batch", s->batch,
                    "File of lines MEDIA<TAB>TRANSCRIPT (no transcript: a .lab/.TextGrid/.align beside the media, "
                    "else recognition): each into OUTDIR/NAME/, the model loaded once, lines in parallel");
  synth->add_option("--shard", s->shard, "With --batch: only part I of N of its lines (I/N, a stable partition by name)");
  s->labels.add_to(synth);  // none given: phone recognition
  synth->add_option("--method", s->method,
                    "Method, by name or alias: any the model holds ('talkhead methods' lists them; "
                    "'optimise' and 'predict' name the SSGPDM's Algorithms 1 and 2). Default: the one with the "
                    "best validation ACC for the kind of labels given");
  add_synthesis_options(synth, s->options, s->no_smoothness);
  synth->add_option("-o,--output", s->output, "Output directory")->required();
  synth->add_option("--export", s->exports,
                    "Lip-sync files into the output directory: a comma list of tsv, json, xml, dat, ovr "
                    "(cues.*), mouth (mouth.csv, mouth.json), or all");
  synth->add_option("--extended-shapes", s->export_options.cues.extended_shapes,
                    "Cue shapes G, H, X allowed in the exported cues ('' for none)")
      ->capture_default_str();
  synth->add_flag("--strict-face", s->strict_face,
                  "Refuse a video whose face does not look like the model's speaker (default: a warning)");
  synth->add_option("--frequency-warp", s->frequency_warp,
                    "Vocal-tract-length warp of the audio the phones are aligned from (above 1 for a voice "
                    "with higher formants than an average man's, below 1 for a deeper one), or auto: a voice "
                    "judged unlike the speaker's has its phones aligned with the warp, of 0.88, 1 and 1.24, "
                    "at which it lies nearest the speaker's")
      ->capture_default_str();
  synth->add_option("--dat-fps", s->export_options.dat_fps, "Frame rate of exported .dat frame numbers")
      ->capture_default_str();
  s->frontend.add_to(synth);
  actions.push_back({synth, [s] { return run_synth(*s); }});

  auto e = std::make_shared<EvalCommand>();
  auto* ev = app.add_subcommand("eval", "AMSE and ACC (the paper's Table 1) of synthesis against fitted video");
  ev->add_option("--model", e->models, "Model file; repeat for several")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  ev->add_option("CORPUS", e->corpus, "Corpus directory");
  ev->add_option("--shard", e->shard, "Only part I of N of the split (I/N, a stable partition by name)");
  ev->add_option("--merge", e->merge, "Evaluation files (eval --json of shards) to merge into one table")
      ->allow_extra_args(true);
  ev->add_option("--split", e->split, "Test sentences (e.g. splits/test.txt)");
  ev->add_option("--methods", e->methods, "Comma-separated method names (default: all the models provide)");
  ev->add_flag("--json", e->json, "Print JSON");
  ev->add_flag("--recognize", e->recognize, "Label test sentences by phone recognition instead of their files");
  add_synthesis_options(ev, e->options, e->no_smoothness);
  e->frontend.add_to(ev);
  actions.push_back({ev, [e] { return run_eval(*e); }});
}

}  // namespace talkhead::cli
