// `train --methods`: only the methods asked for (and what they need), a model without the
// SSGPDM that synth, eval and methods take; `train --json`: what each stage and method cost.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <thread>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace talkhead::test {
namespace {

struct Trainings {
  std::filesystem::path dir;
  nlohmann::json full, alone;
};

// The same small training twice: every method, then dnn-window alone.
const Trainings& trainings() {
  static const Trainings t = [] {
    Trainings x;
    x.dir = temp_dir("train-methods");
    std::ifstream in(mini_corpus() / "splits/train.txt");
    std::string name, train, validation;
    for (int k = 0; k < 11 && in >> name; ++k) (k < 8 ? train : validation) += name + "\n";
    put(x.dir / "train.txt", train);
    put(x.dir / "validation.txt", validation);
    const std::string base = "-q train " + quote(mini_corpus().string()) + " --split " +
                             quote((x.dir / "train.txt").string()) + " --validation " +
                             quote((x.dir / "validation.txt").string()) + " --cache " +
                             quote((x.dir / "cache").string()) +
                             " --max-frames 20 --texture-scale 0.25 --train-iterations 10 --dnn-hidden 32"
                             " --dnn-depth 1 --dnn-epochs 3 --stream-hidden 32 --stream-depth 1 --json -o ";
    auto full = run_talkhead(base + quote((x.dir / "full.thm").string()));
    EXPECT_EQ(full.exit_code, 0) << full.err;
    auto alone = run_talkhead(base + quote((x.dir / "alone.thm").string()) + " --methods dnn-window");
    EXPECT_EQ(alone.exit_code, 0) << alone.err;
    x.full = nlohmann::json::parse(full.out, nullptr, false);
    x.alone = nlohmann::json::parse(alone.out, nullptr, false);
    return x;
  }();
  return t;
}

double acc_of(const nlohmann::json& j, const std::string& method, const std::string& labels) {
  for (const auto& v : j["validation"])
    if (v["method"] == method && v["labels"] == labels) return v["acc"].get<double>();
  ADD_FAILURE() << "no " << labels << " score of " << method << " in " << j.dump();
  return -1;
}

TEST(CliTrainMethods, ANetworkAloneScoresAsInTheFullTraining) {
  const auto& t = trainings();
  ASSERT_TRUE(t.full.is_object() && t.alone.is_object());
  ASSERT_EQ(t.alone["methods"].size(), 1u);
  EXPECT_EQ(t.alone["methods"][0]["name"], "dnn-window");
  EXPECT_EQ(t.alone["trained_states"], 0);
  EXPECT_GT(t.full["trained_states"].get<int>(), 0);
  for (const std::string labels : {"aligned", "recognised"})
    EXPECT_EQ(acc_of(t.alone, "dnn-window", labels), acc_of(t.full, "dnn-window", labels)) << labels;
  EXPECT_EQ(t.alone["default_aligned"], "dnn-window");
}

TEST(CliTrainMethods, TheJsonReportsEveryStageAndMethod) {
  const auto& t = trainings();
  for (const char* stage : {"aam_and_fits", "state_models", "validation_scores"})
    EXPECT_GE(t.full["stages"][stage].get<double>(), 0.0) << stage;
  // A stage's figure sums its tasks' seconds, which ran side by side: at most the wall time
  // on every core.
  EXPECT_GT(t.full["stages"]["aam_and_fits"].get<double>(), 0.0);
  EXPECT_LE(t.full["stages"]["aam_and_fits"].get<double>(),
            t.full["seconds"].get<double>() * std::max(1u, std::thread::hardware_concurrency()));
  std::size_t timed = 0;
  for (const auto& m : t.full["methods"]) timed += m.contains("seconds");
  EXPECT_EQ(timed, t.full["methods"].size() - 2) << "every method but the SSGPDM's two (timed as state_models)";
  EXPECT_EQ(t.full["model"], (t.dir / "full.thm").string());
}

// The training graph as it ran: every task once with its inputs, and a critical path that is a
// chain of inputs whose seconds add up to the figure given.
TEST(CliTrainMethods, TheJsonListsTheTasksAndTheirCriticalPath) {
  const auto& t = trainings();
  std::map<std::string, nlohmann::json> tasks;
  for (const auto& task : t.full["tasks"]) tasks[task["id"].get<std::string>()] = task;
  EXPECT_EQ(tasks.size(), t.full["tasks"].size()) << "a task listed twice";
  for (const char* id : {"aam", "features", "model", "method/dnn-window", "states/0", "scores/dnn-window"})
    EXPECT_TRUE(tasks.count(id)) << id;
  EXPECT_GT(tasks.at("model")["bytes"].get<double>(), 0);
  const auto& path = t.full["critical_path"]["tasks"];
  ASSERT_GE(path.size(), 3u);
  double seconds = 0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const auto& task = tasks.at(path[k].get<std::string>());
    seconds += task["seconds"].get<double>();
    if (k > 0) {
      const auto& inputs = task["inputs"];
      EXPECT_NE(std::find(inputs.begin(), inputs.end(), path[k - 1]), inputs.end()) << path[k - 1] << " -> " << path[k];
    }
  }
  EXPECT_NEAR(seconds, t.full["critical_path"]["seconds"].get<double>(), 1e-9);
  EXPECT_LE(seconds, t.full["seconds"].get<double>());
}

TEST(CliTrainMethods, AModelWithoutTheSsgpdmSynthesisesEvaluatesAndLists) {
  const auto& t = trainings();
  const std::string model = quote((t.dir / "alone.thm").string());
  const auto methods = run_talkhead("methods --model " + model + " --json");
  ASSERT_EQ(methods.exit_code, 0) << methods.err;
  EXPECT_EQ(nlohmann::json::parse(methods.out)["methods"], nlohmann::json::array({"dnn-window"}));
  const auto synth = run_talkhead("-q synth --model " + model + " " + quote(mini_video("bbaf3s").string()) +
                                  " --transcript 'bin blue at f three soon' -o " + quote((t.dir / "s").string()));
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  EXPECT_EQ(nlohmann::json::parse(synth.out)["method"], "dnn-window");
  const auto paper = run_talkhead("-q synth --model " + model + " " + quote(mini_video("bbaf3s").string()) +
                                  " --method optimise -o " + quote((t.dir / "p").string()));
  EXPECT_EQ(paper.exit_code, 2) << "the model has no SSGPDM: " << paper.err;
  const auto eval = run_talkhead("-q eval --model " + model + " " + quote(mini_corpus().string()) + " --split " +
                                 quote((t.dir / "validation.txt").string()) + " --json --cache " +
                                 quote((t.dir / "cache").string()));
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(nlohmann::json::parse(eval.out)["methods"].size(), 1u);
  const auto bad = run_talkhead("train " + quote(mini_corpus().string()) + " -o x.thm --methods no-such");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no-such"), std::string::npos) << bad.err;
  // --methods names what is trained: the flags that switch methods may not contradict it.
  for (const std::string args : {"--methods dnn-window --no-networks", "--methods dnn-window --sparse-sgpdm",
                                 "--methods ''", "--methods ssgpdm-phoneme-optimise"})
    EXPECT_EQ(run_talkhead("train " + quote(mini_corpus().string()) + " -o x.thm " + args).exit_code, 2) << args;
}

// dnn-conv is trained only when --methods names it; its record reads back, and synth uses it
// with its context (a frame depends on R frames either side) as any method.
TEST(CliTrainMethods, TheConvolutionalNetworkIsTrainedWhenAskedForAndSynthesises) {
  const auto& t = trainings();
  for (const auto& m : t.full["methods"]) EXPECT_NE(m["name"], "dnn-conv") << "trained unasked";
  const auto dir = temp_dir("train-conv");
  std::ifstream in(mini_corpus() / "splits/train.txt");
  std::string name, train, validation;
  for (int k = 0; k < 11 && in >> name; ++k) (k < 8 ? train : validation) += name + "\n";
  put(dir / "train.txt", train);
  put(dir / "validation.txt", validation);
  const auto model = dir / "conv.thm";
  const auto r = run_talkhead("-q train " + quote(mini_corpus().string()) + " --split " + quote((dir / "train.txt").string()) +
                              " --validation " + quote((dir / "validation.txt").string()) + " --cache " +
                              quote((t.dir / "cache").string()) +
                              " --texture-scale 0.25 --methods dnn-conv --conv-channels 16 --conv-depth 2 --conv-epochs 3"
                              " --json -o " + quote(model.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["methods"].size(), 1u);
  EXPECT_EQ(j["methods"][0]["name"], "dnn-conv");
  EXPECT_NE(j["methods"][0]["settings"].get<std::string>().find("conv 16x2"), std::string::npos) << j["methods"][0];
  EXPECT_EQ(j["default_aligned"], "dnn-conv");
  const auto synth = run_talkhead("-q synth --model " + quote(model.string()) + " " + quote(mini_video("bbaf3s").string()) +
                                  " --transcript 'bin blue at f three soon' --method dnn-conv -o " +
                                  quote((dir / "s").string()));
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const auto out = nlohmann::json::parse(synth.out);
  EXPECT_EQ(out["method"], "dnn-conv");
  EXPECT_GT(out["frames"].get<int>(), 50) << out;
  for (const std::string bad : {"--conv-depth 7", "--conv-channels 0", "--conv-dropout 1"})
    EXPECT_NE(run_talkhead("train " + quote(mini_corpus().string()) + " -o x.thm --methods dnn-conv " + bad).exit_code, 0)
        << bad;
}

// Without --validation, 10 % of 20 or more training sentences are held out, scored and chosen
// by; --no-validation holds none out.
TEST(CliTrainMethods, WithoutAValidationSplitTrainingHoldsOutAndScores) {
  const auto dir = temp_dir("train-held-out");
  std::ifstream in(mini_corpus() / "splits/train.txt");
  std::string name, train;
  for (int k = 0; k < 20 && in >> name; ++k) train += name + "\n";
  put(dir / "train.txt", train);
  const std::string base = "-q train " + quote(mini_corpus().string()) + " --split " + quote((dir / "train.txt").string()) +
                           " --cache " + quote((dir / "cache").string()) +
                           " --max-frames 20 --texture-scale 0.25 --methods phone-regression --json -o ";
  auto r = run_talkhead(base + quote((dir / "held.thm").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["held_out"].size(), 2u) << j.dump();
  EXPECT_EQ(j["sentences"], 18);
  for (const auto& held : j["held_out"]) EXPECT_NE(train.find(held.get<std::string>() + "\n"), std::string::npos);
  ASSERT_EQ(j["validation"].size(), 2u);  // phone-regression with aligned and with recognised phones
  EXPECT_EQ(j["validation"][0]["sentences"], 2);
  EXPECT_EQ(j["default_aligned"], "phone-regression");
  const auto synth = run_talkhead("-q synth --model " + quote((dir / "held.thm").string()) + " " +
                                  quote(mini_video("bbaf3s").string()) + " --transcript 'bin blue at f three soon' -o " +
                                  quote((dir / "s").string()));
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  EXPECT_NE(nlohmann::json::parse(synth.out)["method_chosen_by"].get<std::string>().find("validation"), std::string::npos)
      << synth.out;

  r = run_talkhead(base + quote((dir / "none.thm").string()) + " --no-validation");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto none = nlohmann::json::parse(r.out);
  EXPECT_EQ(none["held_out"].size(), 0u);
  EXPECT_EQ(none["sentences"], 20);
  EXPECT_EQ(none["validation"].size(), 0u);
  EXPECT_EQ(run_talkhead(base + "x.thm --no-validation --validation " + quote((dir / "train.txt").string())).exit_code, 2);
}

}  // namespace
}  // namespace talkhead::test
