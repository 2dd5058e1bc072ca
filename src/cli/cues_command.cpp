// talkhead cues: Rhubarb-compatible mouth cues of a media file.
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/frontend_options.hpp"
#include "cli/json_output.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "cues/cue_exporter.hpp"
#include <talkhead/talkhead.hpp>

namespace talkhead::cli {
namespace {

struct CuesCommand {
  std::string media, output, format = "tsv", dictionary, model, method, batch, shard;
  double dat_fps = 24;
  bool triphones = false;
  CueOptions cues;
  LabelArgs labels;
};

// One media file's cue file text.
std::string cue_text(const CuesCommand& c, const CueExporter& exporter, const Animator* animator,
                     const std::filesystem::path& media, const LabelSource& source, const LabelerOptions& labeler) {
  const LipSync sync = animator ? lip_sync_following_model(*animator, media, source, c.method, labeler, c.cues)
                                : lip_sync_of_media(media, source, labeler, c.cues);
  return exporter.text(sync.track, {media.string(), sync.seconds, c.dat_fps, c.cues.idle_shape()});
}

// --batch: every line of the list into OUTDIR/NAME.EXT, lines in parallel; a failed line is
// reported and the others go on; exit 1 at the end if any failed.
int run_cues_batch(const CuesCommand& c, const CueExporter& exporter, const Animator* animator,
                   const LabelerOptions& labeler, const Shard& shard) {
  const auto lines = lines_of_shard(read_batch(c.batch), shard);
  const std::filesystem::path out = c.output;
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out))
    throw InputError(out.string(), "exists and is not a directory");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError(out.string(), "cannot be created (" + ec.message() + ")");
  const auto errors = run_batch(lines, [&](const BatchLine& line) {
    write_file_atomic(out / (line.name + exporter.extension()),
                      cue_text(c, exporter, animator, line.media, line.labels, labeler));
  });
  nlohmann::json j = {{"lines", nlohmann::json::array()}, {"failed", 0}};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    nlohmann::json line = {{"name", lines[i].name}, {"media", lines[i].media.string()}, {"ok", errors[i].empty()}};
    if (errors[i].empty()) {
      line["file"] = (out / (lines[i].name + exporter.extension())).string();
    } else {
      std::cerr << "talkhead: error: " << errors[i] << "\n";
      line["error"] = errors[i];
      j["failed"] = j["failed"].get<int>() + 1;
    }
    j["lines"].push_back(line);
  }
  print_json(j);
  return j["failed"].get<int>() ? 1 : 0;
}

int run_cues(const CuesCommand& c) {
  if (c.batch.empty() == c.media.empty()) throw UsageError("give either MEDIA or --batch LIST");
  if (!c.batch.empty() && c.output.empty()) throw UsageError("--batch writes into -o OUTDIR");
  if (!c.shard.empty() && c.batch.empty()) throw UsageError("--shard takes part of a --batch list");
  if (!c.batch.empty() && c.labels.source(false).kind != LabelSource::Kind::recognize)
    throw UsageError("--batch takes its labels from the list (a transcript per line, or a label file beside the media)");
  const LabelSource source = c.labels.source(false);
  Shard shard;
  const CueExporter* exporter = nullptr;
  check_options([&] {
    exporter = &cue_exporter(c.format);
    c.cues.validate();
    if (!c.shard.empty()) shard = Shard::parse(c.shard);
  });
  if (!(c.dat_fps > 0 && c.dat_fps <= 1000)) throw UsageError("--dat-fps must be in (0, 1000]");
  if (c.batch.empty() && !c.output.empty() &&
      !std::filesystem::is_directory(std::filesystem::absolute(c.output).parent_path()))
    throw InputError(c.output, "output directory does not exist");
  LabelerOptions labeler;
  labeler.dictionary = c.dictionary;
  labeler.recognizer.context_independent = !c.triphones;
  labeler.aligner.find_unmatched = false;  // as synth: cues follow the phones alike, and fast
  std::optional<Animator> animator;
  if (!c.model.empty()) animator.emplace(Animator::load(c.model));
  const Animator* with = animator ? &*animator : nullptr;
  if (!c.batch.empty()) return run_cues_batch(c, *exporter, with, labeler, shard);
  const std::string text = cue_text(c, *exporter, with, c.media, source, labeler);
  if (c.output.empty()) std::cout << text;
  else write_file_atomic(c.output, text);
  return 0;
}

}  // namespace

void add_cues_command(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<CuesCommand>();
  auto* cmd = app.add_subcommand("cues", "Mouth cues for animation tools (Rhubarb Lip Sync's shapes and formats)");
  cmd->add_option("MEDIA", c->media, "Audio or video file");
  cmd->add_option("--batch", c->batch,
                  "File of lines MEDIA<TAB>TRANSCRIPT (as synth --batch): each into OUTDIR/NAME.EXT, lines in parallel");
  cmd->add_option("--shard", c->shard, "With --batch: only part I of N of its lines (I/N, a stable partition by name)");
  c->labels.add_to(cmd);  // none given: phone recognition
  cmd->add_option("--format", c->format, "tsv, json, xml, dat (Moho switch data) or ovr (OVRLipSync visemes)")
      ->capture_default_str();
  cmd->add_option("--model", c->model, "Model file: cues follow its synthesised mouth (and the phones)");
  cmd->add_option("--method", c->method, "With --model: the synthesis method (default: the model's best)");
  cmd->add_option("--extended-shapes", c->cues.extended_shapes, "Which of G, H, X may be used ('' for none)")
      ->capture_default_str();
  cmd->add_option("--dat-fps", c->dat_fps, "Frame rate of .dat frame numbers")->capture_default_str();
  cmd->add_option("-o,--output", c->output, "File to write (default: standard output); with --batch, a directory");
  cmd->add_option("--dict", c->dictionary, "CMUdict-format pronouncing dictionary (default: pocketsphinx-en-us's)");
  cmd->add_flag("--triphones", c->triphones, "Recognition with triphones (40x slower)");
  actions.push_back({cmd, [c] { return run_cues(*c); }});
}

}  // namespace talkhead::cli
