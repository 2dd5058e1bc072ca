// talkhead demo: the end-to-end demonstration on the embedded corpus.
#include <iostream>

#include "cli/commands.hpp"
#include "corpus/corpus.hpp"
#include "corpus/inspect.hpp"

namespace talkhead::cli {
namespace {

struct DemoOptions {
  std::string corpus = std::string(TALKHEAD_SOURCE_DIR) + "/data/grid-s1-mini";
  std::string out = "out/demo";
};

int run_demo(const DemoOptions& o) {
  Corpus corpus = scan_corpus(o.corpus);
  auto reports = inspect_corpus(corpus.sentences);
  std::size_t frames = 0, bad = 0;
  for (auto& r : reports) {
    frames += r.frames;
    bad += !r.problem.empty();
  }
  std::cout << "talkhead demo on " << o.corpus << ": " << reports.size() << " sentences, " << frames
            << " frames at 25 fps, " << bad << " unusable\n\n"
            << "Built so far: media I/O, corpus and label readers, MFCC (sphinxbase), the VLMM over phone\n"
            << "labels (talkhead vlmm ...) and the SGPDM core (library).\n"
            << "Not built yet: phone forced alignment, the Active Appearance Model, SSGPDM training,\n"
            << "synthesis and evaluation, so this demo cannot yet train a talking head or write a video.\n";
  return bad ? 1 : 0;
}

}  // namespace

void add_demo_command(CLI::App& app, Actions& actions) {
  auto o = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand("demo", "Train on 40 embedded sentences, test on 10, write videos");
  cmd->add_option("--corpus", o->corpus, "Corpus directory")->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory")->capture_default_str();
  actions.push_back({cmd, [o] { return run_demo(*o); }});
}

}  // namespace talkhead::cli
