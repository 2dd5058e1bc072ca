// talkhead corpus info
#include <fmt/format.h>

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/json_output.hpp"
#include "corpus/corpus.hpp"
#include "corpus/inspect.hpp"
#include "cli/frontend_options.hpp"
#include "cli/model_tables.hpp"

namespace talkhead::cli {
namespace {

struct InfoOptions {
  std::string dir, split;
  bool json = false, skip_bad = false, speech = false;
  FrontEndArgs frontend;  // its cache, dictionary and recogniser flags (info has its own --skip-bad)
};

// The usable sentences labelled (through the cache, as training labels them). A sentence
// that cannot be labelled is added to `bad`.
std::vector<SentenceData> labelled(const InfoOptions& o, const std::vector<SentenceFiles>& usable, nlohmann::json& bad) {
  PrepareReport prepared = prepare(usable, o.frontend.options(), o.frontend.cache(), /*skip_bad=*/true);
  for (const auto& problem : prepared.skipped) {
    nlohmann::json name = nullptr;  // the sentence whose file the problem names
    for (const auto& s : usable)
      if (problem.rfind(s.media.string(), 0) == 0) name = s.name;
    bad.push_back({{"sentence", name}, {"problem", problem}});
  }
  return std::move(prepared.sentences);
}

// The speech lines of the text report; `speech` is speech_json(sentences).
void print_speech(const std::vector<SentenceData>& sentences, const nlohmann::json& speech) {
  std::cout << "speech     " << coverage_line(data_coverage(sentences)) << "\n";
  std::string cut;
  for (const auto& f : speech["files"])
    if (f["utterances"].size() > 1) cut += fmt::format(" {} ({})", f["name"].get<std::string>(), f["utterances"].size());
  std::cout << "utterances " << speech["utterances"].get<std::size_t>();
  if (!cut.empty()) std::cout << "; cut at pauses:" << cut;
  std::cout << "\n";
  if (const auto w = speech["coverage"]["warning"].get<std::string>(); !w.empty())
    std::cerr << "corpus: warning: " << w << "\n";
  for (const auto& f : speech["files"])
    if (const auto w = f["warning"].get<std::string>(); !w.empty()) std::cerr << "corpus: warning: " << w << "\n";
}

int corpus_info(const InfoOptions& o) {
  Corpus corpus = scan_corpus(o.dir);
  auto sentences = o.split.empty() ? corpus.sentences : read_split(o.split, corpus);
  auto reports = inspect_corpus(sentences);
  std::size_t frames = 0, usable = 0;
  std::vector<SentenceFiles> readable;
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
    for (const auto& sentence : sentences)
      if (sentence.name == r.name) readable.push_back(sentence);
    frames += r.frames;
    duration += r.duration;
    if (r.has_video) rates[r.fps]++;
    for (auto& k : r.label_kinds) kinds[k]++;
  }
  for (auto& p : corpus.orphan_labels)
    bad.push_back({{"sentence", p.stem().string()}, {"problem", p.string() + ": label file without media"}});
  double fps = rates.empty() ? 0.0 : rates.rbegin()->first;
  const std::vector<SentenceData> sentences_labelled =
      o.speech && !readable.empty() ? labelled(o, readable, bad) : std::vector<SentenceData>{};
  const nlohmann::json speech = o.speech && !readable.empty() ? speech_json(sentences_labelled) : nlohmann::json(nullptr);
  if (o.json) {
    nlohmann::json j = {{"corpus", o.dir}, {"split", o.split.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.split)},
                        {"sentences", reports.size()}, {"usable", usable}, {"frames", frames},
                        {"duration_s", duration}, {"fps", fps}, {"labels", kinds}, {"unusable", bad}};
    if (o.speech) j["speech"] = speech;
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
    if (!speech.is_null()) print_speech(sentences_labelled, speech);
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
  auto* info = corpus->add_subcommand(
      "info", "Sentences, frames, duration, frame rate, label kinds, unusable items; with --speech, speech and cuts");
  info->add_option("DIR", o->dir, "Corpus directory")->required();
  info->add_option("--split", o->split, "Only the sentences listed in this file");
  info->add_flag("--json", o->json, "Print JSON");
  info->add_flag("--skip-bad", o->skip_bad, "Exit 0 even if some items are unusable");
  info->add_flag("--speech", o->speech,
                 "Also label every usable sentence (cached, as training does): minutes of speech, phones and visemes "
                 "covered, and the utterances long takes are cut into");
  o->frontend.cache_dir.add_to(info);
  info->add_flag("--no-cache", o->frontend.no_cache, "Compute the labels afresh, store nothing");
  info->add_option("--dict", o->frontend.dictionary, "CMUdict-format pronouncing dictionary (default: pocketsphinx-en-us's)");
  info->add_flag("--triphones", o->frontend.triphones, "Recognise unlabelled sentences with triphones (40x slower)");
  actions.push_back({info, [o] { return corpus_info(*o); }});
}

}  // namespace talkhead::cli
