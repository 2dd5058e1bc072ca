// talkhead label
#include <iomanip>
#include <iostream>
#include <cmath>
#include <sstream>

#include "cli/commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "media/media.hpp"
#include "phonetics/labeler.hpp"

namespace talkhead::cli {
namespace {

struct LabelCommand {
  std::string media, align, lab, textgrid, transcript, output, dictionary;
  bool recognize = false, frames = false, triphones = false;
};

LabelSource source_of(const LabelCommand& c) {
  int given = !c.align.empty() + !c.lab.empty() + !c.textgrid.empty() + !c.transcript.empty() + c.recognize;
  if (given != 1) throw UsageError("give exactly one of --align, --lab, --textgrid, --transcript, --recognize");
  if (c.recognize) return {LabelSource::Kind::recognize, ""};
  if (!c.transcript.empty()) return {LabelSource::Kind::transcript, c.transcript};
  if (!c.align.empty()) return {LabelSource::Kind::align, c.align};
  if (!c.lab.empty()) return {LabelSource::Kind::lab, c.lab};
  return {LabelSource::Kind::textgrid, c.textgrid};
}

// Video frames at 25 Hz when the media has video, else ceil(duration * 25).
std::size_t frame_count(const std::string& media, const Audio& audio) {
  try {
    auto v = decode_video(media, {25.0, false});
    if (!v.frames.empty()) return v.frames.size();
  } catch (const InputError&) {
    // audio-only media
  }
  return static_cast<std::size_t>(std::ceil(audio.duration() * 25.0 - 1e-9));
}

int run_label(const LabelCommand& c) {
  LabelSource source = source_of(c);
  if (!c.output.empty() && !std::filesystem::is_directory(std::filesystem::absolute(c.output).parent_path()))
    throw InputError(c.output, "output directory does not exist");
  Audio audio = decode_audio(c.media, 16000);
  LabelerOptions options;
  options.dictionary = c.dictionary;
  options.recognizer.context_independent = !c.triphones;
  Labeler labeler(options);
  PhoneAlignment phones = labeler.label(audio, source, c.media);
  if (!c.output.empty()) write_htk_lab(c.output, to_segments(phones));
  if (c.frames) {
    std::ostringstream out;
    auto labels = frame_labels(phones, frame_count(c.media, audio));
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
  cmd->add_option("--align", c->align, "GRID word alignment: align each word's phones inside its span");
  cmd->add_option("--lab", c->lab, "HTK phone label file (read as is)");
  cmd->add_option("--textgrid", c->textgrid, "TextGrid with a phone tier (read as is)");
  cmd->add_option("--transcript", c->transcript, "Text spoken: forced alignment over the whole utterance");
  cmd->add_flag("--recognize", c->recognize, "No text: PocketSphinx phone recognition");
  cmd->add_option("-o,--output", c->output, "HTK .lab file to write (100 ns units)");
  cmd->add_flag("--frames", c->frames, "Print one line per 25 Hz frame: INDEX<TAB>PHONE<TAB>WORD");
  cmd->add_option("--dict", c->dictionary, "CMUdict-format pronouncing dictionary (default: pocketsphinx-en-us's)");
  cmd->add_flag("--triphones", c->triphones, "Recognition with triphones (40x slower; not more accurate on GRID)");
  actions.push_back({cmd, [c] { return run_label(*c); }});
}

}  // namespace talkhead::cli
