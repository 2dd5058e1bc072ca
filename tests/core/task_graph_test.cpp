#include "core/task_graph.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace talkhead {
namespace {

// A diamond a -> (b, c) -> d whose results spell out what each task read.
TaskGraph diamond(std::atomic<int>* running = nullptr, std::atomic<int>* most = nullptr) {
  auto work = [running, most](std::string text) {
    if (running) {
      const int now = ++*running;
      int seen = most->load();
      while (now > seen && !most->compare_exchange_weak(seen, now)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      --*running;
    }
    return text;
  };
  TaskGraph g;
  g.add({"a", {}, [work](const TaskInputs&) { return work("a"); }});
  g.add({"b", {"a"}, [work](const TaskInputs& in) { return work(in.at("a") + "b"); }});
  g.add({"c", {"a"}, [work](const TaskInputs& in) { return work(in.at("a") + "c"); }});
  g.add({"d", {"b", "c"}, [work](const TaskInputs& in) { return work(in.at("b") + "+" + in.at("c") + "d"); }});
  return g;
}

TEST(TaskGraph, EveryTaskReadsItsInputsResults) {
  for (int threads : {1, 2, 4}) {
    LocalRunOptions o;
    o.threads = threads;
    const LocalRun run = run_locally(diamond(), o);
    EXPECT_EQ(run.results.at("d"), "ab+acd") << threads << " threads";
    EXPECT_EQ(run.results.size(), 4u);
    EXPECT_EQ(run.timings.size(), 4u);
  }
}

TEST(TaskGraph, IndependentTasksRunSideBySideUpToTheThreadCount) {
  for (int threads : {1, 2}) {
    std::atomic<int> running = 0, most = 0;
    LocalRunOptions o;
    o.threads = threads;
    run_locally(diamond(&running, &most), o);
    EXPECT_EQ(most.load(), threads) << "b and c are independent";
  }
}

TEST(TaskGraph, RefusesATaskBeforeItsInputsAndASecondId) {
  TaskGraph g;
  EXPECT_THROW(g.add({"b", {"a"}, [](const TaskInputs&) { return std::string(); }}), std::invalid_argument);
  g.add({"a", {}, [](const TaskInputs&) { return std::string(); }});
  EXPECT_THROW(g.add({"a", {}, [](const TaskInputs&) { return std::string(); }}), std::invalid_argument);
  EXPECT_THROW(g.task("z"), std::out_of_range);
}

TEST(TaskGraph, TheFirstFailureInGraphOrderIsRethrownAndItsDependentsNeverRun) {
  for (int threads : {1, 2}) {
    std::atomic<bool> d_ran = false;
    TaskGraph g;
    g.add({"a", {}, [](const TaskInputs&) { return std::string("a"); }});
    g.add({"b", {"a"}, [](const TaskInputs&) -> std::string { throw std::runtime_error("b failed"); }});
    g.add({"c", {"a"}, [](const TaskInputs&) -> std::string {
             std::this_thread::sleep_for(std::chrono::milliseconds(20));
             throw std::runtime_error("c failed");
           }});
    g.add({"d", {"b", "c"}, [&](const TaskInputs&) {
             d_ran = true;
             return std::string();
           }});
    LocalRunOptions o;
    o.threads = threads;
    try {
      run_locally(g, o);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "b failed") << threads << " threads";
    }
    EXPECT_FALSE(d_ran);
  }
}

TEST(TaskGraph, RunOneTaskAsAnotherExecutorWould) {
  const TaskGraph g = diamond();
  EXPECT_EQ(g.run("d", {{"b", "xb"}, {"c", "yc"}}), "xb+ycd");
  EXPECT_THROW(g.run("d", {{"b", "xb"}}), std::invalid_argument);  // c's result missing
}

TEST(TaskGraph, ATaskRunsOnOneOpenMpThreadUnlessWide) {
  TaskGraph g;
  g.add({"narrow", {}, [](const TaskInputs&) { return std::to_string(omp_get_max_threads()); }});
  g.add({"wide", {}, [](const TaskInputs&) { return std::to_string(omp_get_max_threads()); }, true});
  LocalRunOptions o;
  o.threads = 3;
  const LocalRun run = run_locally(g, o);
  EXPECT_EQ(run.results.at("narrow"), "1");
  EXPECT_EQ(run.results.at("wide"), "3");
}

TEST(TaskGraph, CriticalPathIsTheLongestChainOfInputs) {
  // a(1) -> b(5) -> d(1); a -> c(2) -> d; e(6) alone: a, b, d = 7 beats e = 6.
  const std::vector<TaskTiming> t = {{"a", {}, 0, 1},          {"e", {}, 0, 6},          {"c", {"a"}, 1, 2},
                                     {"b", {"a"}, 1, 5},       {"d", {"b", "c"}, 6, 1}};
  double seconds = 0;
  EXPECT_EQ(critical_path(t, &seconds), (std::vector<std::string>{"a", "b", "d"}));
  EXPECT_DOUBLE_EQ(seconds, 7);
  EXPECT_TRUE(critical_path({}).empty());
}

}  // namespace
}  // namespace talkhead
