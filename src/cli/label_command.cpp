// talkhead label
#include <iomanip>
#include <iostream>
#include <cmath>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/frontend_options.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "media/media.hpp"
#include "phonetics/labeler.hpp"
#include <talkhead/talkhead.hpp>

namespace talkhead::cli {
namespace {

struct LabelCommand {
  std::string media, output, dictionary;
  bool frames = false, triphones = false;
  double frequency_warp = 1.0;
  LabelArgs labels;
};

int run_label(const LabelCommand& c) {
  LabelSource source = c.labels.source(true);
  if (!c.output.empty() && !std::filesystem::is_directory(std::filesystem::absolute(c.output).parent_path()))
    throw InputError(c.output, "output directory does not exist");
  if (!(c.frequency_warp >= kMinAlignWarp && c.frequency_warp <= kMaxAlignWarp))
    throw UsageError("--frequency-warp: must be from 0.5 to 2");
  LabelerOptions options;
  options.dictionary = c.dictionary;
  options.aligner.frequency_warp = c.frequency_warp;
  options.recognizer.context_independent = !c.triphones;
  const MediaLabels labelled = label_media(c.media, source, options, c.frames);
  const PhoneAlignment& phones = labelled.phones;
  if (!c.output.empty()) write_htk_lab(c.output, to_segments(phones));
  if (c.frames) {
    std::ostringstream out;
    const auto& labels = labelled.frames;
    for (std::size_t k = 0; k < labels.size(); ++k) out << k << '\t' << labels[k].phone << '\t' << labels[k].word << '\n';
    std::cout << out.str();
  } else if (c.output.empty()) {
    std::ostringstream out;
    out << std::fixed << std::setprecision(3);
    for (const auto& p : phones) out << p.start << '\t' << p.end << '\t' << p.phone << '\t' << p.word << '\n';
    std::cout << out.str();
  }
  return 0;
}

}  // namespace

void add_label_command(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<LabelCommand>();
  auto* cmd = app.add_subcommand("label", "Phone labels of a media file: forced alignment or phone recognition");
  cmd->add_option("MEDIA", c->media, "Audio or video file")->required();
  c->labels.add_to(cmd);
  cmd->add_option("-o,--output", c->output, "HTK .lab file to write (100 ns units)");
  cmd->add_flag("--frames", c->frames, "Print one line per 25 Hz frame: INDEX<TAB>PHONE<TAB>WORD");
  cmd->add_option("--dict", c->dictionary, "CMUdict-format pronouncing dictionary (default: pocketsphinx-en-us's)");
  cmd->add_option("--frequency-warp", c->frequency_warp,
                  "Vocal-tract-length warp of the audio the phones are aligned from: above 1 for a voice with "
                  "higher formants than an average man's, below 1 for a deeper one (1: none)")
      ->capture_default_str();
  cmd->add_flag("--triphones", c->triphones, "Recognition with triphones (40x slower; not more accurate on GRID)");
  actions.push_back({cmd, [c] { return run_label(*c); }});
}

}  // namespace talkhead::cli
