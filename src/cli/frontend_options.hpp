// Command-line options shared by every command that reads a corpus' features and labels.
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include <iostream>

#include "core/error.hpp"
#include "frontend/frontend.hpp"
#include <talkhead/talkhead.hpp>

namespace talkhead::cli {

// --cache DIR: the cache directory, or Cache::default_dir() when not given.
struct CacheDirArg {
  std::string dir;
  void add_to(CLI::App* cmd) {
    cmd->add_option("--cache", dir, "Cache directory (default: $TALKHEAD_CACHE or ~/.cache/talkhead)");
  }
  Cache open() const { return Cache(dir.empty() ? Cache::default_dir() : std::filesystem::path(dir)); }
};

struct FrontEndArgs {
  CacheDirArg cache_dir;
  std::string dictionary;
  bool no_cache = false, triphones = false, skip_bad = false;

  void add_to(CLI::App* cmd) {
    cache_dir.add_to(cmd);
    cmd->add_flag("--no-cache", no_cache, "Compute everything afresh, store nothing");
    cmd->add_option("--dict", dictionary, "CMUdict-format pronouncing dictionary (default: pocketsphinx-en-us's)");
    cmd->add_flag("--triphones", triphones, "Recognise unlabelled sentences with triphones (40x slower)");
    cmd->add_flag("--skip-bad", skip_bad, "Leave out sentences that cannot be read (reported) instead of failing");
  }
  FrontEndOptions options() const {
    FrontEndOptions o;
    o.labeler.dictionary = dictionary;
    o.labeler.recognizer.context_independent = !triphones;
    return o;
  }
  Cache cache() const { return no_cache ? Cache() : cache_dir.open(); }
};

// The label-source options of `label` and `synth`: at most one of them; `label` needs one,
// `synth` falls back to phone recognition.
struct LabelArgs {
  std::string align, lab, textgrid, transcript, transcript_file;
  bool recognize = false;

  void add_to(CLI::App* cmd) {
    cmd->add_option("--align", align, "GRID word alignment: align each word's phones inside its span");
    cmd->add_option("--lab", lab, "HTK phone label file (read as is)");
    cmd->add_option("--textgrid", textgrid, "TextGrid with a phone tier (read as is)");
    cmd->add_option("--transcript", transcript, "Text spoken: forced alignment over the whole utterance");
    cmd->add_option("--transcript-file", transcript_file,
                    "File of the text spoken (as --transcript; for text too long for a command line)");
    cmd->add_flag("--recognize", recognize, "No text: PocketSphinx phone recognition");
  }
  LabelSource source(bool required) const {
    int given = !align.empty() + !lab.empty() + !textgrid.empty() + !transcript.empty() + !transcript_file.empty() +
                recognize;
    if (given > 1 || (required && given == 0))
      throw UsageError(std::string("give ") + (required ? "exactly" : "at most") +
                       " one of --align, --lab, --textgrid, --transcript, --transcript-file, --recognize");
    if (!transcript.empty()) return {LabelSource::Kind::transcript, transcript};
    if (!transcript_file.empty()) return LabelSource::from_transcript_file(transcript_file);
    if (!align.empty()) return {LabelSource::Kind::align, align};
    if (!lab.empty()) return {LabelSource::Kind::lab, lab};
    if (!textgrid.empty()) return {LabelSource::Kind::textgrid, textgrid};
    return {LabelSource::Kind::recognize, ""};
  }
};

// prepare_split with the command's front-end options, listing skipped sentences on stderr.
inline PreparedSplit prepare_corpus(const std::string& dir, const std::string& split, const FrontEndArgs& args,
                                     bool recognize = false, const Shard& shard = {}) {
  PreparedSplit out = prepare_split(dir, split, args.options(), args.cache(), args.skip_bad, recognize, shard);
  for (const auto& s : out.skipped) std::cerr << "talkhead: skipped: " << s << "\n";
  return out;
}

}  // namespace talkhead::cli
