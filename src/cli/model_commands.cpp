// talkhead train | synth | eval
#include <fmt/format.h>

#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/json_output.hpp"
#include "cli/frontend_options.hpp"
#include "cli/model_io.hpp"
#include "pipeline/batch.hpp"
#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "render/render.hpp"

namespace talkhead::cli {
namespace {

struct TrainCommand {
  std::string corpus, split, validation, output, switching = "vlmm", state_report, points = "lower-face";
  TrainOptions options;
  bool paper = false;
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

int run_train(TrainCommand& c) {
  if (c.paper) c.options.use_paper_configuration();  // CLI11 refuses the options it sets
  // One set of network options, two input windows, the model's seed.
  auto& nets = c.options.baselines;
  const int audio_context = nets.audio_network.input_context;
  nets.audio_network = nets.phone_network;
  nets.audio_network.input_context = audio_context;
  nets.phone_network.seed = nets.audio_network.seed = c.options.seed;
  // The stream network keeps its own window and size, and trains on the same schedule.
  auto& stream = nets.stream_network;
  const auto& shared = nets.phone_network;
  stream.dropout = shared.dropout;
  stream.learning_rate = shared.learning_rate;
  stream.weight_decay = shared.weight_decay;
  stream.batch = shared.batch;
  stream.max_epochs = shared.max_epochs;
  stream.patience = shared.patience;
  stream.seed = shared.seed;
  if (c.switching == "phoneme") c.options.switching = Switching::phoneme;
  else if (c.switching != "vlmm") throw UsageError("--switching must be vlmm or phoneme");
  check_options([&] {
    c.options.aam.points = PointSet::parse(c.points);
    c.options.validate();
  });
  auto data = prepare_corpus(c.corpus, c.split, c.frontend);
  PreparedCorpus validation;
  PreparedCorpus recognised;  // the same sentences by phone recognition, to score methods without text
  if (!c.validation.empty()) {
    validation = prepare_corpus(c.corpus, c.validation, c.frontend);
    recognised = prepare_corpus(c.corpus, c.validation, c.frontend, true);
    if (recognised.media != validation.media) throw InputError(c.validation, "sentences differ between label kinds");
  }
  TrainReport report;
  auto model = train_model(data, c.options, c.frontend.cache(), &report, validation, recognised);
  model.save(c.output);
  if (!c.state_report.empty()) write_state_report(c.state_report, model, report);
  std::cerr << "train: " << report.sentences << " sentences, " << report.frames << " frames, " << report.states
            << " states (" << report.trained << " trained, " << report.fallen_back << " use a suffix state's model), "
            << model.aam().params() << " AAM parameters, baselines";
  for (const auto& b : model.baselines()) std::cerr << " " << b->name() << " (" << b->settings() << ")";
  std::cerr << std::fixed << std::setprecision(1) << "; " << report.seconds << " s (AAM and fits "
            << report.frontend_seconds << " s, SGPDMs " << report.sgpdm_seconds << " s";
  for (const auto& [name, sec] : report.baseline_seconds) std::cerr << ", " << name << " " << sec << " s";
  if (report.scoring_seconds > 0) std::cerr << ", validation scores " << report.scoring_seconds << " s";
  std::cerr << ") -> " << c.output << "\n";
  print_method_scores(std::cerr, model);
  return 0;
}

struct MethodsCommand {
  std::string model;
  bool json = false;
};

int run_methods(const MethodsCommand& c) {
  TalkingHeadModel model = TalkingHeadModel::load(c.model);
  if (!c.json) {
    for (const auto& m : model.methods()) std::cout << m << "\n";
    print_method_scores(std::cout, model);
    return 0;
  }
  nlohmann::json j = {{"model", c.model},
                      {"methods", model.methods()},
                      {"default_aligned", model.default_method(LabelOrigin::aligned)},
                      {"default_recognised", model.default_method(LabelOrigin::recognised)},
                      {"validation", nlohmann::json::array()}};
  for (const auto& s : model.method_scores())
    j["validation"].push_back({{"method", s.method}, {"labels", to_string(s.labels)}, {"acc", s.acc},
                               {"amse", s.amse}, {"sentences", s.sentences}});
  print_json(j);
  return 0;
}

struct SynthCommand {
  std::string model, media, output, method, exports, batch;
  ExportOptions export_options;
  bool no_smoothness = false;
  LabelArgs labels;
  SynthesisOptions options;
  FrontEndArgs frontend;
};

// --batch: every line into OUTDIR/NAME/, two at a time; a failed line is reported and the
// others go on; exit 1 at the end if any failed.
int run_batch_list(const Animator& animator, const std::string& method, const SynthesisOptions& o,
                   const SynthCommand& c, const ExportOptions& exports) {
  const auto lines = read_batch(c.batch);
  std::vector<nlohmann::json> summaries(lines.size());
  const auto errors = run_batch(lines, [&](const BatchLine& line) {
    summaries[&line - lines.data()] = synthesize_to_directory(animator, line.media, line.labels, method, o,
                                                              std::filesystem::path(c.output) / line.name,
                                                              c.frontend, exports);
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
  if (!c.batch.empty() && c.labels.source(false).kind != LabelSource::Kind::recognize)
    throw UsageError("--batch takes its labels from the list (a transcript per line, or a label file beside the media)");
  SynthesisOptions o = c.options;
  o.smoothness = !c.no_smoothness;
  check_options([&] { o.validate(); });
  const LabelSource source = c.labels.source(false);
  ExportOptions exports = c.export_options;
  check_options([&] {
    if (!c.exports.empty()) exports.names = parse_exports(c.exports);
    exports.validate();
  });
  auto known = [](const std::vector<std::string>& names, const std::string& m) {
    return std::find(names.begin(), names.end(), m) != names.end();
  };
  auto list = [](const std::vector<std::string>& names) {
    std::string out;
    for (const auto& m : names) out += " " + m;
    return out;
  };
  const bool short_name = c.method == "optimise" || c.method == "predict";
  if (!c.method.empty() && !short_name && !known(method_names(), c.method))
    throw UsageError("--method: no method is called '" + c.method + "'; methods:" + list(method_names()));
  const Animator animator = Animator::load(c.model, c.frontend.options());
  // The SSGPDM's algorithms by their short names, as before issue 15.
  const auto methods = animator.methods();
  const std::string method = short_name ? methods[c.method == "optimise" ? 0 : 1] : c.method;
  if (!method.empty() && !known(methods, method))
    throw UsageError("--method: " + c.model + " has no method '" + method + "'; it has" + list(methods));
  if (!c.batch.empty()) return run_batch_list(animator, method, o, c, exports);
  auto summary = synthesize_to_directory(animator, c.media, source, method, o, c.output, c.frontend, exports);
  print_json(summary);
  return 0;
}

}  // namespace

nlohmann::json synthesize_to_directory(const Animator& animator, const std::filesystem::path& media,
                                       const LabelSource& source, const std::string& method,
                                       const SynthesisOptions& o, const std::filesystem::path& out,
                                       const FrontEndArgs& args, const ExportOptions& exports) {
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out))
    throw InputError(out.string(), "exists and is not a directory");
  AnimateOptions options;
  options.method = method;
  options.synthesis = o;
  options.frontend = args.options();
  options.render = false;  // write() draws the video as it encodes it: memory bounded by a batch
  AnimationSummary s;
  nlohmann::json files = nlohmann::json::array();
  if (exports.names.empty()) {
    s = animator.animate_to(media, source, options, out);  // speech of any length in bounded memory
  } else {  // the exports are made of the whole animation
    const Animation a = animator.animate(media, source, options);
    s = summary_of(a, animator.write(a, media, out));
    const LipSync sync = lip_sync_of_animation(a, animator.model(), animator.mouth_range(), exports.cues);
    for (const auto& p : write_exports(sync, exports, media, out)) files.push_back(p.string());
  }
  if (s.unseen_phone_frames)
    std::cerr << "talkhead: warning: " << s.unseen_phone_frames
              << " frames have phones the model never saw; they use the start state's model\n";
  nlohmann::json summary = {{"frames", s.frames},
                            {"method", s.method},
                            {"method_chosen_by", s.chosen_by},
                            {"labels", to_string(s.labels)},
                            {"unseen_phone_frames", s.unseen_phone_frames},
                            {"video", (out / "video.mp4").string()}};
  if (!files.empty()) summary["exports"] = files;
  if (s.score) {
    summary["mse"] = s.score->mse;
    summary["cc"] = s.score->cc;
    summary["lip_rmse_px"] = s.score->lip_rmse_px;
    summary["compare"] = (out / "compare.mp4").string();
  }
  return summary;
}

void print_method_scores(std::ostream& out, const TalkingHeadModel& model) {
  const auto& scores = model.method_scores();
  if (scores.empty()) {
    out << "no validation scores (trained without --validation): synth defaults to " << model.methods().front()
        << "\n";
    return;
  }
  auto acc = [&](const std::string& m, LabelOrigin o) -> std::string {
    for (const auto& s : scores)
      if (s.method == m && s.labels == o) return fmt::format("{:.4f}", s.acc);
    return "-";
  };
  out << fmt::format("{:<24}{:>10}{:>12}   (validation ACC, {} sentences)\n", "method", "aligned", "recognised",
                     scores.front().sentences);
  for (const auto& m : model.methods())
    out << fmt::format("{:<24}{:>10}{:>12}\n", m, acc(m, LabelOrigin::aligned), acc(m, LabelOrigin::recognised));
  out << "synth's default: " << model.default_method(LabelOrigin::aligned) << " with a transcript or alignment, "
      << model.default_method(LabelOrigin::recognised) << " with recognised phones\n";
}

void print_evaluation(const Evaluation& e, bool recognized) {
  std::cout << e.sentences << " test sentences" << (recognized ? " (labels by phone recognition)" : "") << "\n";
  std::cout << std::left << std::setw(26) << "method" << std::right << std::setw(22) << "AMSE" << std::setw(20)
            << "ACC" << std::setw(9) << "NMSE" << std::setw(11) << "lip px" << "\n";
  std::cout << std::fixed;
  for (const auto& m : e.methods)
    std::cout << std::left << std::setw(26) << m.name << std::right << std::setprecision(5) << std::setw(10) << m.amse
              << " +- " << std::setw(8) << m.amse_sd << std::setprecision(4) << std::setw(9) << m.acc << " +- "
              << std::setw(7) << m.acc_sd << std::setw(9) << m.nmse << std::setprecision(2) << std::setw(11)
              << m.lip_rmse_px << "\n";
}

namespace {

struct EvalCommand {
  std::vector<std::string> models;
  std::string corpus, split, methods;
  bool json = false, recognize = false, no_smoothness = false;
  SynthesisOptions options;
  FrontEndArgs frontend;
};

int run_eval(const EvalCommand& c) {
  check_options([&] { c.options.validate(); });
  std::vector<TalkingHeadModel> loaded;
  for (const auto& m : c.models) loaded.push_back(TalkingHeadModel::load(m));
  std::vector<const TalkingHeadModel*> models;
  for (const auto& m : loaded) models.push_back(&m);
  auto data = prepare_corpus(c.corpus, c.split, c.frontend, c.recognize);
  SynthesisOptions o = c.options;
  o.smoothness = !c.no_smoothness;
  std::vector<std::string> methods;
  if (!c.methods.empty())
    for (auto& m : split(c.methods, ',')) methods.push_back(trim(m));
  Evaluation e = evaluate(models, data.sentences, data.media, methods, o, c.frontend.cache());
  if (c.json) {
    nlohmann::json j = {{"corpus", c.corpus}, {"split", c.split}, {"sentences", e.sentences},
                        {"labels", c.recognize ? "recognized" : "corpus"}};
    j["methods"] = nlohmann::json::array();
    for (const auto& m : e.methods)
      j["methods"].push_back({{"name", m.name}, {"amse", m.amse}, {"amse_sd", m.amse_sd}, {"acc", m.acc},
                              {"acc_sd", m.acc_sd}, {"nmse", m.nmse}, {"lip_rmse_px", m.lip_rmse_px},
                              {"acc_speech", m.acc_speech}, {"acc_silence", m.acc_silence},
                              {"acc_by_param", m.acc_by_param},
                              {"synthesis_s_per_sentence", m.synthesis_seconds / std::max<std::size_t>(1, m.sentences)}});
    print_json(j);
    return 0;
  }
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
  auto* cmd = app.add_subcommand("methods", "The synthesis methods a model holds, with their validation scores");
  cmd->add_option("--model", c->model, "Model file from 'talkhead train'")->required();
  cmd->add_flag("--json", c->json, "Print JSON");
  actions.push_back({cmd, [c] { return run_methods(*c); }});
}

void add_network_options(CLI::App* train, BaselineOptions& b) {
  auto& o = b.phone_network;
  train->add_flag("!--no-networks", b.networks, "Skip the sliding-window networks (dnn-window, dnn-window-audio, dnn-stream)");
  train->add_option("--dnn-context", o.input_context, "dnn-window input: phone frames t-K..t+K")->capture_default_str();
  train->add_flag("!--dnn-phones-only", b.phone_network_audio, "dnn-window sees the phones alone, not the MFCC too");
  train->add_option("--dnn-audio-context", b.audio_network.input_context,
                    "dnn-window-audio input: MFCC frames t-K..t+K")
      ->capture_default_str();
  train->add_option("--dnn-output-context", o.output_context, "Networks predict frames t-M..t+M, averaged")
      ->capture_default_str();
  train->add_option("--dnn-hidden", o.hidden, "Units per hidden layer")->capture_default_str();
  train->add_option("--dnn-depth", o.depth, "Hidden layers (1..4)")->capture_default_str();
  train->add_option("--dnn-dropout", o.dropout, "Dropout rate after each hidden layer")->capture_default_str();
  train->add_option("--dnn-learning-rate", o.learning_rate, "Adam's step size")->capture_default_str();
  train->add_option("--dnn-weight-decay", o.weight_decay, "Adam's weight decay")->capture_default_str();
  train->add_option("--dnn-batch", o.batch, "Mini-batch frames")->capture_default_str();
  train->add_option("--dnn-epochs", o.max_epochs, "Most epochs")->capture_default_str();
  train->add_option("--dnn-patience", o.patience, "Epochs without a better validation error before stopping")
      ->capture_default_str();
  train->add_flag("!--no-stream-network", b.stream_network_on, "Skip dnn-stream, the network for live audio");
  train->add_option("--stream-context", b.stream_network.input_context,
                    "dnn-stream: half-width K of its MFCC window (2K - look-ahead past frames)")
      ->capture_default_str();
  train->add_option("--stream-lookahead", b.stream_lookahead, "dnn-stream: frames of future audio it may see")
      ->capture_default_str();
  train->add_option("--stream-hidden", b.stream_network.hidden, "dnn-stream: units per hidden layer")
      ->capture_default_str();
  train->add_option("--stream-depth", b.stream_network.depth, "dnn-stream: hidden layers")->capture_default_str();
}

void add_sparse_options(CLI::App* train, BaselineOptions& b) {
  auto& o = b.sparse_sgpdm;
  train->add_flag("--sparse-sgpdm", b.sparse_sgpdm_on,
                  "Also train sgpdm-sparse, one whole-corpus SGPDM with inducing points (issue 14)");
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
  train->add_option("CORPUS", t->corpus, "Corpus directory")->required();
  train->add_option("--split", t->split, "Training sentences (e.g. splits/train.txt)");
  train->add_option("--validation", t->validation, "Sentences choosing the baselines' settings (splits/validation.txt)");
  train->add_option("-o,--output", t->output, "Model file to write")->required();
  train->add_option("--switching", t->switching, "Switching states: vlmm, or phoneme (the paper's comparison)")
      ->capture_default_str();
  train->add_option("--max-frames", t->options.max_frames_per_state, "Frames per state model (cap)")
      ->capture_default_str();
  train->add_option("--min-frames", t->options.min_frames_per_state, "Frames a state needs for its own model")
      ->capture_default_str();
  train->add_option("--max-memory", t->options.vlmm.max_memory, "VLMM maximum memory")->capture_default_str();
  train->add_option("--threshold", t->options.vlmm.threshold, "VLMM pruning threshold")->capture_default_str();
  train->add_option("--latent-dim", t->options.sgpdm.latent_dim, "SGPDM latent dimension")->capture_default_str();
  train->add_option("--seed", t->options.seed, "Seed of the per-state sampling")->capture_default_str();
  train->add_option("--points", t->points, "The AAM's points: lower-face, all (68), or indices like 0-16,27-35,48-67")
      ->capture_default_str();
  train->add_option("--texture-scale", t->options.aam.texture_scale, "AAM reference frame size relative to the faces")
      ->capture_default_str();
  train->add_option("--prototypes-per-phone", t->options.prototypes.per_phone,
                    "AAM prototype frames drawn per phone (markup is automatic: hundreds are cheap)")
      ->capture_default_str();
  train->add_option("--prototypes-silence", t->options.prototypes.silence, "AAM prototype frames drawn from silence")
      ->capture_default_str();
  train->add_flag("!--no-pose-normalise", t->options.pose_normalise, "Keep per-sentence parameter means");
  train->add_option("--audio-context", t->options.audio_context,
                    "State models see MFCC frames t-K..t+K (0: one frame, as the paper)")
      ->capture_default_str();
  train->add_option("--label-context", t->options.label_context,
                    "State models also see the visemes of frames t-K..t+K (0: off, as the paper)")
      ->capture_default_str();
  train->add_option("--label-step", t->options.label_step, "Frames between the label context's samples")
      ->capture_default_str();
  train->add_option("--train-iterations", t->options.sgpdm.optimise.max_iterations,
                    "Optimiser iterations per state model")
      ->capture_default_str();
  train->add_option("--dynamics-snr", t->options.sgpdm.dynamics_snr,
                    "Signal : noise variance of the latent dynamics (the paper's 100:1)")
      ->capture_default_str();
  train->add_flag("--back-constraints", t->options.sgpdm.back_constraints,
                  "State models' latent points as a kernel regression of their audio (eq. 8)");
  train->add_option("--inducing", t->options.sgpdm.inducing,
                    "State models with more frames than this are sparse GPs with this many inducing points "
                    "(0: exact, as the paper; with --max-frames, all of a state's data)")
      ->capture_default_str();
  auto* paper = train->add_flag("--paper", t->paper,
                                "The paper's configuration of the SSGPDM-VLMM (SCG, 4+1 prototypes per phone/silence, "
                                "d = 6, SNR 100, one MFCC frame per state; README)");
  for (const char* name : {"--switching", "--latent-dim", "--dynamics-snr", "--back-constraints", "--inducing",
                           "--audio-context", "--label-context", "--label-step", "--prototypes-per-phone",
                           "--prototypes-silence"})
    paper->excludes(train->get_option(name));
  add_network_options(train, t->options.baselines);
  add_sparse_options(train, t->options.baselines);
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
  s->labels.add_to(synth);  // none given: phone recognition
  synth->add_option("--method", s->method,
                    "Method: ssgpdm-vlmm-optimise (Algorithm 1; or just 'optimise'), ssgpdm-vlmm-predict "
                    "(Algorithm 2; 'predict'), mean-face, window-regression, phone-regression, voice-puppetry, "
                    "dnn-window, dnn-window-audio -- any the model holds ('talkhead methods' lists them). "
                    "Default: the one with the best validation ACC for the kind of labels given");
  add_synthesis_options(synth, s->options, s->no_smoothness);
  synth->add_option("-o,--output", s->output, "Output directory")->required();
  synth->add_option("--export", s->exports,
                    "Lip-sync files into the output directory: a comma list of tsv, json, xml, dat, ovr "
                    "(cues.*), mouth (mouth.csv, mouth.json), or all");
  synth->add_option("--extended-shapes", s->export_options.cues.extended_shapes,
                    "Cue shapes G, H, X allowed in the exported cues ('' for none)")
      ->capture_default_str();
  synth->add_option("--dat-fps", s->export_options.dat_fps, "Frame rate of exported .dat frame numbers")
      ->capture_default_str();
  s->frontend.add_to(synth);
  actions.push_back({synth, [s] { return run_synth(*s); }});

  auto e = std::make_shared<EvalCommand>();
  auto* ev = app.add_subcommand("eval", "AMSE and ACC (the paper's Table 1) of synthesis against fitted video");
  ev->add_option("--model", e->models, "Model file; repeat for several")
      ->required()
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  ev->add_option("CORPUS", e->corpus, "Corpus directory")->required();
  ev->add_option("--split", e->split, "Test sentences (e.g. splits/test.txt)");
  ev->add_option("--methods", e->methods, "Comma-separated method names (default: all the models provide)");
  ev->add_flag("--json", e->json, "Print JSON");
  ev->add_flag("--recognize", e->recognize, "Label test sentences by phone recognition instead of their files");
  add_synthesis_options(ev, e->options, e->no_smoothness);
  e->frontend.add_to(ev);
  actions.push_back({ev, [e] { return run_eval(*e); }});
}

}  // namespace talkhead::cli
