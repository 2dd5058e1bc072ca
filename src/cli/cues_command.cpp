// talkhead cues: Rhubarb-compatible mouth cues of a media file.
#include <iostream>

#include "cli/commands.hpp"
#include "cli/frontend_options.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "cues/cue_exporter.hpp"
#include <talkhead/talkhead.hpp>

namespace talkhead::cli {
namespace {

struct CuesCommand {
  std::string media, output, format = "tsv", dictionary, model, method;
  double dat_fps = 24;
  bool triphones = false;
  CueOptions cues;
  LabelArgs labels;
};

// Cues that follow the model's synthesised mouth (no rendering, no fit of an input video).
LipSync from_model(const CuesCommand& c, const LabelSource& source, const LabelerOptions& labeler) {
  const Animator animator = Animator::load(c.model);
  AnimateOptions o;
  o.method = c.method;
  o.render = false;
  o.fit_input_video = false;
  o.frontend.labeler = labeler;
  const Animation a = animator.animate(c.media, source, o);
  return lip_sync_of_animation(a, animator.model(), animator.mouth_range(), c.cues);
}

int run_cues(const CuesCommand& c) {
  const LabelSource source = c.labels.source(false);
  const CueExporter* exporter = nullptr;
  check_options([&] {
    exporter = &cue_exporter(c.format);
    c.cues.validate();
  });
  if (!(c.dat_fps > 0 && c.dat_fps <= 1000)) throw UsageError("--dat-fps must be in (0, 1000]");
  if (!c.output.empty() && !std::filesystem::is_directory(std::filesystem::absolute(c.output).parent_path()))
    throw InputError(c.output, "output directory does not exist");
  LabelerOptions labeler;
  labeler.dictionary = c.dictionary;
  labeler.recognizer.context_independent = !c.triphones;
  const LipSync sync = c.model.empty() ? lip_sync_of_media(c.media, source, labeler, c.cues) : from_model(c, source, labeler);
  const std::string text = exporter->text(sync.track, {c.media, sync.seconds, c.dat_fps, c.cues.idle_shape()});
  if (c.output.empty()) std::cout << text;
  else write_file_atomic(c.output, text);
  return 0;
}

}  // namespace

void add_cues_command(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<CuesCommand>();
  auto* cmd = app.add_subcommand("cues", "Mouth cues for animation tools (Rhubarb Lip Sync's shapes and formats)");
  cmd->add_option("MEDIA", c->media, "Audio or video file")->required();
  c->labels.add_to(cmd);  // none given: phone recognition
  cmd->add_option("--format", c->format, "tsv, json, xml, dat (Moho switch data) or ovr (OVRLipSync visemes)")
      ->capture_default_str();
  cmd->add_option("--model", c->model, "Model file: cues follow its synthesised mouth (and the phones)");
  cmd->add_option("--method", c->method, "With --model: the synthesis method (default: the model's best)");
  cmd->add_option("--extended-shapes", c->cues.extended_shapes, "Which of G, H, X may be used ('' for none)")
      ->capture_default_str();
  cmd->add_option("--dat-fps", c->dat_fps, "Frame rate of .dat frame numbers")->capture_default_str();
  cmd->add_option("-o,--output", c->output, "File to write (default: standard output)");
  cmd->add_option("--dict", c->dictionary, "CMUdict-format pronouncing dictionary (default: pocketsphinx-en-us's)");
  cmd->add_flag("--triphones", c->triphones, "Recognition with triphones (40x slower)");
  actions.push_back({cmd, [c] { return run_cues(*c); }});
}

}  // namespace talkhead::cli
