#include "model/training_graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "mini_training.hpp"

namespace talkhead {
namespace {

PreparedSplit split_of(const test::MiniTraining& t) {
  PreparedSplit p{t.data, t.media, {}, {}};
  for (std::size_t i = 0; i < t.data.size(); ++i) p.positions.push_back(i);
  return p;
}

// Another executor as a worker process sees it: each task handed copies of its inputs'
// results alone, in an order run_locally never uses (the last ready task first).
std::map<std::string, std::string> run_one_at_a_time_backwards(const TaskGraph& g) {
  std::map<std::string, std::string> results;
  std::set<std::string> left;
  for (const auto& t : g.tasks()) left.insert(t.id);
  while (!left.empty()) {
    const Task* next = nullptr;
    for (const auto& t : g.tasks())
      if (left.count(t.id) &&
          std::all_of(t.inputs.begin(), t.inputs.end(), [&](const std::string& i) { return results.count(i) > 0; }))
        next = &t;  // the last ready one
    std::map<std::string, std::string> inputs;
    for (const auto& i : next->inputs) inputs[i] = results.at(i);
    results[next->id] = g.run(next->id, inputs);
    left.erase(next->id);
  }
  return results;
}

// The contract every executor relies on: the same model bytes whoever runs the tasks, in any
// order, on any number of threads, and those of TalkingHeadModel::train.
TEST(TrainingGraph, EveryExecutorGivesTheSameModelBytes) {
  const auto train = test::mini_training(8);
  const TrainOptions o = test::quick_train_options();
  const TaskGraph g = training_graph(TrainingSource::of(split_of(train)), o, Cache());
  LocalRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const std::string serial = run_locally(g, one).results.at("model");
  EXPECT_TRUE(run_locally(g, two).results.at("model") == serial) << "1 vs 2 threads";
  const auto backwards = run_one_at_a_time_backwards(g);
  EXPECT_TRUE(backwards.at("model") == serial) << "tasks one at a time, backwards";
  EXPECT_TRUE(TalkingHeadModel::train(train.data, train.media, o, Cache()).bytes() == serial);
  EXPECT_TRUE(trained_model(backwards).bytes() == serial);
}

TEST(TrainingGraph, HasTheTasksItsHeaderNames) {
  const auto train = test::mini_training(12);
  const auto validation = test::mini_training(3);
  TrainOptions o = test::quick_train_options();
  o.methods.only = {"dnn-window"};
  const TaskGraph g = training_graph(TrainingSource::of(split_of(train), split_of(validation), split_of(validation)),
                                     o, Cache());
  std::vector<std::string> ids;
  for (const auto& t : g.tasks()) ids.push_back(t.id);
  std::vector<std::string> expected = {"frontend/train/0", "frontend/train/1", "aam", "frontend/validation/0",
                                       "fits/train/0", "fits/train/1", "fits/validation/0", "features",
                                       "method/dnn-window"};
  for (std::size_t j = 0; j < training::kStateBuckets; ++j) expected.push_back("states/" + std::to_string(j));
  expected.push_back("frontend/recognised/0");
  expected.push_back("model");
  EXPECT_EQ(ids, expected);
  EXPECT_TRUE(g.task("aam").wide);
  EXPECT_FALSE(g.task("features").wide);
  EXPECT_EQ(training::methods_of(o), std::vector<std::string>{"dnn-window"});
}

TEST(TrainingGraph, TooFewSentencesFailsInTheFeaturesTask) {
  const auto train = test::mini_training(1);
  const TaskGraph g = training_graph(TrainingSource::of(split_of(train)), test::quick_train_options(), Cache());
  try {
    run_locally(g);
    ADD_FAILURE() << "trained on one sentence";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 2 training sentences"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace talkhead
