#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

namespace {
std::string video(const std::string& name) { return quote(mini_video(name).string()); }
}  // namespace

TEST(CliModel, SynthWithABadModelFileFailsCleanly) {
  auto dir = temp_dir("cli-model-bad");
  put(dir / "text.thm", "not a model");
  put(dir / "empty.thm", "");
  for (const char* name : {"text.thm", "empty.thm"}) {
    auto out = dir / (std::string(name) + ".out");
    auto r = run_talkhead("synth --model " + quote((dir / name).string()) + " " + video("bbaf3s") + " -o " +
                          quote(out.string()));
    expect_input_error(r, name);
    EXPECT_FALSE(std::filesystem::exists(out));  // nothing half-written
  }
  expect_input_error(run_talkhead("synth --model " + quote((dir / "missing.thm").string()) + " " + video("bbaf3s") +
                                  " -o " + quote((dir / "o").string())),
                     "missing.thm");
}

TEST(CliModel, UsageErrors) {
  EXPECT_EQ(run_talkhead("synth " + video("bbaf3s") + " -o /tmp/x").exit_code, 2);  // no --model
  EXPECT_EQ(run_talkhead("synth --model m.thm " + video("bbaf3s") + " -o /tmp/x --method fastest").exit_code, 2);
  EXPECT_EQ(run_talkhead("synth --model m.thm " + video("bbaf3s") + " -o /tmp/x --recognize --transcript hi").exit_code,
            2);
  EXPECT_EQ(run_talkhead("train " + quote(mini_corpus().string())).exit_code, 2);  // no -o
  EXPECT_EQ(run_talkhead("eval " + quote(mini_corpus().string())).exit_code, 2);   // no --model
}

TEST(CliModel, TrainOnAMissingOrEmptyCorpus) {
  auto dir = temp_dir("cli-train-empty");
  std::filesystem::create_directories(dir / "corpus");
  expect_input_error(run_talkhead("train " + quote((dir / "corpus").string()) + " -o " + quote((dir / "m.thm").string())),
                     "corpus");
  EXPECT_FALSE(std::filesystem::exists(dir / "m.thm"));
  expect_input_error(run_talkhead("train " + quote((dir / "nowhere").string()) + " -o " + quote((dir / "m.thm").string())),
                     "nowhere");
}
