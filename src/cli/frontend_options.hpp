// Command-line options shared by every command that reads a corpus' features and labels.
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "model/frontend.hpp"

namespace talkhead::cli {

struct FrontEndArgs {
  std::string cache_dir, dictionary;
  bool no_cache = false, triphones = false, skip_bad = false;

  void add_to(CLI::App* cmd) {
    cmd->add_option("--cache", cache_dir, "Cache directory (default: $TALKHEAD_CACHE or ~/.cache/talkhead)");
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
  Cache cache() const {
    if (no_cache) return Cache();
    return Cache(cache_dir.empty() ? Cache::default_dir() : std::filesystem::path(cache_dir));
  }
};

}  // namespace talkhead::cli
