// talkhead demo: the end-to-end demonstration on the embedded corpus — train on its 40
// training sentences, evaluate on the 10 test sentences, synthesise one of them to video.
#include <chrono>
#include <iomanip>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/model_io.hpp"

namespace talkhead::cli {
namespace {

struct DemoOptions {
  std::string corpus = std::string(TALKHEAD_SOURCE_DIR) + "/data/grid-s1-mini";
  std::string out = "out/demo";
  FrontEndArgs frontend;
};

int run_demo(const DemoOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const std::filesystem::path out = o.out;
  std::filesystem::create_directories(out);
  const std::string splits = o.corpus + "/splits/";
  std::cout << "talkhead demo: GRID speaker 1 (CC BY 4.0, Cooke et al. 2006), " << o.corpus << "\n";

  auto train = prepare_corpus(o.corpus, splits + "train.txt", o.frontend);
  TrainReport report;
  TalkingHeadModel model = TalkingHeadModel::train(train.sentences, train.media, {}, o.frontend.cache(), &report);
  model.save(out / "model.thm");
  std::cout << std::fixed << std::setprecision(1) << "trained on " << report.sentences << " sentences ("
            << report.frames << " frames): " << model.aam().params() << " AAM parameters, " << report.states
            << " VLMM states, " << report.trained << " with their own SGPDM, in " << report.seconds << " s\n";

  auto test = prepare_corpus(o.corpus, splits + "test.txt", o.frontend);
  Evaluation e = evaluate({&model}, test.sentences, test.media, {}, {}, o.frontend.cache());
  std::cout << "\n";
  print_evaluation(e, false);

  Corpus corpus = scan_corpus(o.corpus);
  const SentenceFiles first = read_split(splits + "test.txt", corpus).front();
  const Animator animator(std::move(model));
  auto summary = synthesize_to_directory(animator, first.media, LabelSource::from_file(*first.align), "", {},
                                         out / first.name, o.frontend);
  std::cout << "\n" << first.name << ": synthesis " << (out / first.name / "video.mp4").string() << "\n"
            << std::string(first.name.size() + 2, ' ') << "side by side with the recording "
            << (out / first.name / "compare.mp4").string() << "\n"
            << "demo finished in " << std::setprecision(0) << elapsed() << " s\n";
  return 0;
}

}  // namespace

void add_demo_command(CLI::App& app, Actions& actions) {
  auto o = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand("demo", "Train on 40 embedded sentences, test on 10, write videos");
  cmd->add_option("--corpus", o->corpus, "Corpus directory (with splits/train.txt and splits/test.txt)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory")->capture_default_str();
  o->frontend.add_to(cmd);
  actions.push_back({cmd, [o] { return run_demo(*o); }});
}

}  // namespace talkhead::cli
