// talkhead mfcc, talkhead audio
#include <iostream>

#include "audio/features.hpp"
#include "cli/commands.hpp"
#include "core/atomic_file.hpp"
#include "media/media.hpp"

namespace talkhead::cli {
namespace {

struct MfccCommand {
  std::string media, output;
  MfccOptions options;
};

int run_mfcc(const MfccCommand& c) {
  check_options([&] { c.options.validate(); });
  Mfcc mfcc(c.options);
  FeatureMatrix f = mfcc_of_media(c.media, mfcc);
  if (!c.output.empty()) {
    write_feature_csv(c.output, f, "c");
  } else {
    std::cout.precision(7);
    for (Eigen::Index r = 0; r < f.rows(); ++r) {
      for (Eigen::Index k = 0; k < f.cols(); ++k) std::cout << (k ? "," : "") << f(r, k);
      std::cout << '\n';
    }
  }
  return 0;
}

struct AudioCommand {
  std::string media, output;
  int rate = 16000;
  bool raw = false;
};

// The media's sound as WAV, or raw s16le PCM (what `talkhead stream` and /v1/stream take).
int run_audio(const AudioCommand& c) {
  if (c.rate < 8000 || c.rate > 192000) throw UsageError("--rate must be in [8000, 192000] Hz");
  std::string bytes = encode_wav(decode_audio(c.media, c.rate));
  if (c.raw) bytes.erase(0, 44);  // the canonical header of a 16-bit mono PCM WAV
  if (c.output == "-") {
    std::cout.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::cout.flush();
    if (!std::cout) throw InputError("standard output", "cannot be written");
  } else {
    write_file_atomic(c.output, bytes);
  }
  return 0;
}

}  // namespace

void add_audio_commands(CLI::App& app, Actions& actions) {
  {
    auto a = std::make_shared<AudioCommand>();
    auto* cmd = app.add_subcommand("audio", "The sound of a media file as mono 16-bit WAV (or raw PCM) at a rate");
    cmd->add_option("MEDIA", a->media, "Audio or video file")->required();
    cmd->add_option("-o,--output", a->output, "File to write (- for standard output)")->required();
    cmd->add_option("--rate", a->rate, "Sample rate, Hz")->capture_default_str();
    cmd->add_flag("--raw", a->raw, "Raw s16le samples without the WAV header (talkhead stream's input)");
    actions.push_back({cmd, [a] { return run_audio(*a); }});
  }
  auto c = std::make_shared<MfccCommand>();
  auto* cmd = app.add_subcommand("mfcc", "MFCC of a media file, one row per 25 Hz video frame");
  cmd->add_option("MEDIA", c->media, "Audio or video file")->required();
  cmd->add_option("-o,--output", c->output, "CSV file to write (default: stdout, no header)");
  auto& o = c->options;
  cmd->add_option("--ceps", o.num_ceps, "Number of coefficients")->capture_default_str();
  cmd->add_option("--window", o.window_s, "Window length in seconds")->capture_default_str();
  cmd->add_option("--hop", o.hop_s, "Hop in seconds (1/frame rate)")->capture_default_str();
  cmd->add_option("--filters", o.num_filters, "Number of mel filters")->capture_default_str();
  cmd->add_option("--low-hz", o.low_hz, "Lower filterbank edge")->capture_default_str();
  cmd->add_option("--high-hz", o.high_hz, "Upper filterbank edge")->capture_default_str();
  cmd->add_option("--lifter", o.lifter, "Sinusoidal lifter length (0 = none)")->capture_default_str();
  cmd->add_option("--pre-emphasis", o.pre_emphasis, "Pre-emphasis coefficient")->capture_default_str();
  cmd->add_flag("!--no-c0", o.include_c0, "Drop c0 (energy); return c1..cN");
  cmd->add_flag("--cmn", o.cepstral_mean_norm, "Subtract the per-sentence mean of each coefficient");
  cmd->add_option("--transform", o.transform, "sphinxbase transform: legacy, dct, htk")->capture_default_str();
  actions.push_back({cmd, [c] { return run_mfcc(*c); }});
}

}  // namespace talkhead::cli
