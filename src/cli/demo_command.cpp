// talkhead demo: the end-to-end demonstration on the embedded corpus: train on its 40
// training sentences as `talkhead train` does, evaluate on the 10 test sentences, synthesise
// one of them to video. The corpus is the one installed beside the binary
// (BINDIR/../DATADIR/talkhead/grid-s1-mini, DATADIR being share unless configured otherwise;
// the build tree has a link there too), or --corpus.
#include <chrono>
#include <iomanip>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/installed.hpp"
#include "cli/frontend_options.hpp"
#include "cli/model_tables.hpp"

namespace talkhead::cli {
namespace {

struct DemoOptions {
  std::string corpus;  // empty: beside the binary
  std::string out = "out/demo";
  FrontEndArgs frontend;
};

std::filesystem::path installed_corpus() {
  auto dir = installed_data("grid-s1-mini");
  if (dir.empty()) throw InputError("demo", "cannot find the binary's folder; give --corpus");
  return dir;
}

int run_demo(const DemoOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const std::filesystem::path corpus = o.corpus.empty() ? installed_corpus() : std::filesystem::path(o.corpus);
  if (!std::filesystem::is_directory(corpus / "splits"))
    throw InputError(corpus.string(), "is not the embedded corpus (no splits/); give --corpus");
  const std::filesystem::path out = o.out;
  std::filesystem::create_directories(out);
  const std::filesystem::path splits = corpus / "splits";
  std::cout << "talkhead demo: GRID speaker 1 (CC BY 4.0, Cooke et al. 2006), " << corpus.string() << "\n";

  TrainRequest request;
  request.corpus = corpus;
  request.split = splits / "train.txt";
  request.hold_out = false;  // a first result in a minute: trained on all 40, no validation scores
  request.frontend = o.frontend.options();
  request.skip_bad = o.frontend.skip_bad;
  request.skipped = [](const std::string& s) { std::cerr << "talkhead: skipped: " << s << "\n"; };
  TrainReport report;
  TalkingHeadModel model = train_from_corpus(request, o.frontend.cache(), &report);
  model.save(out / "model.thm");
  std::cout << std::fixed << std::setprecision(1) << "trained on " << report.sentences << " sentences ("
            << report.frames << " frames): " << model.aam().params() << " AAM parameters, " << report.states
            << " VLMM states, " << report.trained << " with their own SGPDM, " << model.methods().size()
            << " methods, in " << report.seconds << " s\n";

  auto test = prepare_corpus(corpus.string(), (splits / "test.txt").string(), o.frontend);
  Evaluation e = evaluate({&model}, test.sentences, test.media, {}, {}, o.frontend.cache());
  std::cout << "\n";
  print_evaluation(e, false);

  const SentenceFiles first = read_split(splits / "test.txt", scan_corpus(corpus)).front();
  const Animator animator(std::move(model));
  SynthRequest line;
  line.frontend = o.frontend.options();
  const DirectorySynthesis d =
      synthesize_to_directory(animator, first.media, LabelSource::from_file(*first.align), line, out / first.name);
  for (const auto& w : d.warnings) std::cerr << "talkhead: warning: " << first.media.string() << ": " << w << "\n";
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
  cmd->add_option("--corpus", o->corpus,
                  "Corpus directory with splits/train.txt and splits/test.txt (default: the embedded corpus "
                  "installed beside the binary, BINDIR/../share/talkhead/grid-s1-mini)");
  cmd->add_option("--out", o->out, "Output directory")->capture_default_str();
  o->frontend.add_to(cmd);
  actions.push_back({cmd, [o] { return run_demo(*o); }});
}

}  // namespace talkhead::cli
