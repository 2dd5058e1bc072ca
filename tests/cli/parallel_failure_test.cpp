// Failures inside parallel work (core/failpoint.hpp injects them where real input cannot on
// demand): a library's exception or running out of memory in any parallel stage of training
// is one error line naming what failed, exit 1, and no model file or temporary left.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

namespace {

struct Injected {
  std::string point, message;
};

}  // namespace

TEST(CliParallelFailure, EveryParallelStageOfTrainingFailsCleanly) {
  const auto dir = temp_dir("cli-parallel-failure");
  std::ifstream names(mini_corpus() / "splits/train.txt");
  std::string a, b;
  names >> a >> b;
  put(dir / "train.txt", a + "\n" + b + "\n");
  const std::string train = "-q train " + quote(mini_corpus().string()) + " --split " + quote((dir / "train.txt").string()) +
                            " --cache " + quote((dir / "cache").string()) + " --max-frames 20 --texture-scale 0.25 --train-iterations 5 --dnn-hidden 16"
                            " --dnn-depth 1 --dnn-epochs 1 --stream-hidden 16 --stream-depth 1 -o ";
  for (const Injected& c : {Injected{"prepare", "preparing its features and labels failed: injected failure at prepare"},
                            Injected{"fit", "fitting the AAM failed: injected failure at fit"},
                            Injected{"fit:oom", "out of memory while fitting the AAM"},
                            Injected{"state-model", "training its model failed: injected failure at state-model"},
                            Injected{"state-model:oom", "out of memory while training the state models"},
                            Injected{"method", "mean-face: training it failed: injected failure at method"},
                            Injected{"method:oom", "out of memory while training it"}}) {
    SCOPED_TRACE(c.point);
    const auto out = dir / (c.point + ".thm");
    ASSERT_EQ(setenv("TALKHEAD_FAILPOINT", c.point.c_str(), 1), 0);
    const auto r = run_talkhead(train + quote(out.string()));
    unsetenv("TALKHEAD_FAILPOINT");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("talkhead: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  // Nothing but the split file and the cache is left in the directory: no model, no temporary.
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    entries += e.path().filename() != "train.txt" && e.path().filename() != "cache";
  EXPECT_EQ(entries, 0u);
  EXPECT_EQ(run_talkhead("cache check --cache " + quote((dir / "cache").string())).exit_code, 0);  // no torn entry
  // The same command without an injected failure trains (the failures were the injections').
  const auto r = run_talkhead(train + quote((dir / "ok.thm").string()));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}
