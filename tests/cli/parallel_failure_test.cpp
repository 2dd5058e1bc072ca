// The first parallel stage of training, where a failure costs seconds even under the
// sanitizers (the later stages: parallel_failure_slow_test.cpp).
#include "parallel_failure.hpp"

using namespace talkhead::test;

TEST(CliParallelFailure, TheFeatureStageFailsCleanly) {
  expect_clean_failures("cli-parallel-failure",
                        {{"prepare", "preparing its features and labels failed: injected failure at prepare"},
                         {"prepare:oom", "out of memory while preparing its features and labels"}});
}
