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
  // --batch: instead of MEDIA, with its labels from the list.
  EXPECT_EQ(run_talkhead("synth --model m.thm -o /tmp/x").exit_code, 2);
  EXPECT_EQ(run_talkhead("synth --model m.thm " + video("bbaf3s") + " --batch l.tsv -o /tmp/x").exit_code, 2);
  EXPECT_EQ(run_talkhead("synth --model m.thm --batch l.tsv --transcript hi -o /tmp/x").exit_code, 2);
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
                     "nowhere: no such media file or corpus directory");
}

// Option values out of range are usage errors, found before any work starts (a train run
// would otherwise spend minutes on features and fits first).
TEST(CliModel, OptionValuesOutOfRangeAreUsageErrorsBeforeAnyWork) {
  const std::string corpus = quote(mini_corpus().string());
  const std::string v = video("bbaf3s");
  for (const std::string& args :
       {"train " + corpus + " -o /tmp/x.thm --max-frames -5", "train " + corpus + " -o /tmp/x.thm --latent-dim 0",
        "train " + corpus + " -o /tmp/x.thm --threshold nan", "train " + corpus + " -o /tmp/x.thm --max-memory 0",
        "train " + corpus + " -o /tmp/x.thm --min-frames 50 --max-frames 20",
        "aam build " + corpus + " -o /tmp/x.aam --variance 2", "aam build " + corpus + " -o /tmp/x.aam --texture-scale 0",
        "aam build " + corpus + " -o /tmp/x.aam --per-phone 0", "synth --model /tmp/none.thm " + v + " -o /tmp/o --lowpass -3",
        "synth --model /tmp/none.thm " + v + " -o /tmp/o --lowpass inf", "synth --model /tmp/none.thm " + v + " -o /tmp/o --iterations -1",
        "eval --model /tmp/none.thm " + corpus + " --split x --lowpass 13", "mfcc " + v + " --window -1",
        "mfcc " + v + " --hop nan", "vlmm train " + corpus + " -o /tmp/v.json --max-memory 0",
        "train " + corpus + " -o /tmp/x.thm --paper --latent-dim 3",  // --paper sets it
        "train " + corpus + " -o /tmp/x.thm --paper --label-context 12",
        "train " + corpus + " -o /tmp/x.thm --prototypes-per-phone 0",
        "train " + corpus + " -o /tmp/x.thm --back-constraints --inducing 50"}) {
    auto r = run_talkhead(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
  }
}
