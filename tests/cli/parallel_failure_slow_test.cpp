// Every later parallel stage of training: the AAM fits, the state models, the methods (the
// AAM is built for each, minutes under the sanitizers: slow).
#include "parallel_failure.hpp"

using namespace talkhead::test;

TEST(CliParallelFailure, EveryLaterParallelStageOfTrainingFailsCleanly) {
  expect_clean_failures("cli-parallel-failure-slow",
                        {{"fit", "fitting the AAM failed: injected failure at fit"},
                         {"state-model", "training its model failed: injected failure at state-model"},
                         {"state-model:oom", "out of memory while training the state models"},
                         {"method", "mean-face: training it failed: injected failure at method"},
                         {"method:oom", "out of memory while training it"}});
}
