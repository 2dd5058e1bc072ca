// talkhead prepare: features and labels of a corpus, computed in parallel and cached.
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/json_output.hpp"
#include "cli/frontend_options.hpp"
#include "core/error.hpp"

namespace talkhead::cli {
namespace {

struct PrepareCommand {
  std::string corpus, split, shard;
  bool json = false;
  FrontEndArgs frontend;
};

int run_prepare(const PrepareCommand& c) {
  Shard shard;
  check_options([&] {
    if (!c.shard.empty()) shard = Shard::parse(c.shard);
  });
  Corpus corpus = scan_corpus(c.corpus);
  auto sentences = c.split.empty() ? corpus.sentences : read_split(c.split, corpus);
  if (sentences.empty()) throw InputError(c.corpus, "no sentences");
  std::erase_if(sentences, [&](const SentenceFiles& s) { return !shard.holds(s.name); });
  auto report = prepare(sentences, c.frontend.options(), c.frontend.cache(), c.frontend.skip_bad);
  std::size_t frames = 0;
  std::map<std::string, int> sources;
  for (const auto& s : report.sentences) {
    frames += s.frames;
    sources[s.label_source]++;
  }
  for (const auto& s : report.skipped) std::cerr << "talkhead: skipped: " << s << "\n";
  if (c.json) {
    nlohmann::json j = {{"sentences", report.sentences.size()}, {"skipped", report.skipped},
                        {"frames", frames}, {"label_sources", sources}, {"cache_hits", report.cache_hits}};
    print_json(j);
  } else {
    std::cout << "sentences  " << report.sentences.size() << " (" << report.skipped.size() << " skipped)\n"
              << "frames     " << frames << "\n"
              << "labels    ";
    for (auto& [k, n] : sources) std::cout << " " << k << " (" << n << ")";
    std::cout << "\ncached     " << report.cache_hits << " of " << report.sentences.size() << " already\n";
  }
  return 0;
}

}  // namespace

void add_prepare_command(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<PrepareCommand>();
  auto* cmd = app.add_subcommand("prepare", "Compute and cache the MFCC and phone labels of every sentence");
  cmd->add_option("CORPUS", c->corpus, "Corpus directory")->required();
  cmd->add_option("--split", c->split, "Only the sentences listed in this file");
  cmd->add_option("--shard", c->shard, "Only part I of N of them (I/N, a stable partition by name)");
  cmd->add_flag("--json", c->json, "Print the summary as JSON");
  c->frontend.add_to(cmd);
  actions.push_back({cmd, [c] { return run_prepare(*c); }});
}

}  // namespace talkhead::cli
