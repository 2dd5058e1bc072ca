// talkhead corpus info
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/json_output.hpp"
#include "corpus/corpus.hpp"
#include "corpus/inspect.hpp"

namespace talkhead::cli {
namespace {

struct InfoOptions {
  std::string dir, split;
  bool json = false, skip_bad = false;
};

int corpus_info(const InfoOptions& o) {
  Corpus corpus = scan_corpus(o.dir);
  auto sentences = o.split.empty() ? corpus.sentences : read_split(o.split, corpus);
  auto reports = inspect_corpus(sentences);
  std::size_t frames = 0, usable = 0;
  double duration = 0.0;
  std::map<std::string, int> kinds;
  std::map<double, int> rates;
  nlohmann::json bad = nlohmann::json::array();
  for (const auto& r : reports) {
    if (!r.problem.empty()) {
      bad.push_back({{"sentence", r.name}, {"problem", r.problem}});
      continue;
    }
    ++usable;
    frames += r.frames;
    duration += r.duration;
    if (r.has_video) rates[r.fps]++;
    for (auto& k : r.label_kinds) kinds[k]++;
  }
  for (auto& p : corpus.orphan_labels)
    bad.push_back({{"sentence", p.stem().string()}, {"problem", p.string() + ": label file without media"}});
  double fps = rates.empty() ? 0.0 : rates.rbegin()->first;
  if (o.json) {
    nlohmann::json j = {{"corpus", o.dir}, {"split", o.split.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.split)},
                        {"sentences", reports.size()}, {"usable", usable}, {"frames", frames},
                        {"duration_s", duration}, {"fps", fps}, {"labels", kinds}, {"unusable", bad}};
    print_json(j);
  } else {
    std::cout << "corpus     " << o.dir << "\n"
              << "sentences  " << reports.size() << " (" << usable << " usable)\n"
              << "frames     " << frames << "\n"
              << "duration   " << duration << " s\n"
              << "frame rate " << fps << " fps\n"
              << "labels    ";
    if (kinds.empty()) std::cout << " none";
    for (auto& [k, n] : kinds) std::cout << " " << k << " (" << n << ")";
    std::cout << "\n";
    for (auto& b : bad) std::cout << "unusable   " << b["problem"].get<std::string>() << "\n";
  }
  for (auto& b : bad) std::cerr << "talkhead: error: " << b["problem"].get<std::string>() << "\n";
  return bad.empty() || o.skip_bad ? 0 : 1;
}

}  // namespace

void add_corpus_commands(CLI::App& app, Actions& actions) {
  auto* corpus = app.add_subcommand("corpus", "Inspect a corpus directory");
  corpus->require_subcommand(1);
  auto o = std::make_shared<InfoOptions>();
  auto* info = corpus->add_subcommand("info", "Sentences, frames, duration, frame rate, label kinds, unusable items");
  info->add_option("DIR", o->dir, "Corpus directory")->required();
  info->add_option("--split", o->split, "Only the sentences listed in this file");
  info->add_flag("--json", o->json, "Print JSON");
  info->add_flag("--skip-bad", o->skip_bad, "Exit 0 even if some items are unusable");
  actions.push_back({info, [o] { return corpus_info(*o); }});
}

}  // namespace talkhead::cli
