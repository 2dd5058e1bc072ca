#include "model/training_graph.hpp"

#include <gtest/gtest.h>

namespace talkhead {
namespace {

using Plan = std::vector<std::pair<std::size_t, std::size_t>>;

TEST(ChunkPlan, ShortSentencesGoTenToATask) {
  EXPECT_EQ(training::chunk_plan(25, {}), (Plan{{0, 10}, {10, 20}, {20, 25}}));
  EXPECT_EQ(training::chunk_plan(25, std::vector<double>(25, 3.0)), (Plan{{0, 10}, {10, 20}, {20, 25}}));
  EXPECT_EQ(training::chunk_plan(0, {}), Plan{});
}

TEST(ChunkPlan, ALongTakeIsATaskOfItsOwn) {
  EXPECT_EQ(training::chunk_plan(3, std::vector<double>(3, 60.0)), (Plan{{0, 1}, {1, 2}, {2, 3}}));
  // A take among sentences is a chunk of its own; sentences close a chunk once their media
  // reach 30 s.
  EXPECT_EQ(training::chunk_plan(5, {3, 3, 60, 3, 3}), (Plan{{0, 2}, {2, 3}, {3, 5}}));
  EXPECT_EQ(training::chunk_plan(2, {1, 60}), (Plan{{0, 1}, {1, 2}}));
  EXPECT_EQ(training::chunk_plan(4, {20, 9, 1, 40}), (Plan{{0, 3}, {3, 4}}));
  EXPECT_EQ(training::chunk_plan(4, {20, 15, 1, 2}), (Plan{{0, 2}, {2, 4}}));
  // Unknown lengths (0) count by number alone.
  EXPECT_EQ(training::chunk_plan(12, std::vector<double>(12, 0.0)), (Plan{{0, 10}, {10, 12}}));
  EXPECT_THROW(training::chunk_plan(3, {1, 2}), std::invalid_argument);
}

TEST(ChunkPlan, ASourceChunksItsRecognisedPartAsTheSentencesItLabels) {
  TrainingSource s;
  s.train = 3;
  s.validation = 12;
  s.train_seconds = {60, 60, 60};
  EXPECT_EQ(s.chunks(TrainingPart::train).size(), 3u);
  EXPECT_EQ(s.chunks(TrainingPart::validation).size(), 2u);
  EXPECT_EQ(s.chunks(TrainingPart::recognised).size(), 2u);
  s.recognised_of_train = true;
  EXPECT_EQ(s.chunks(TrainingPart::recognised).size(), 3u);
}

}  // namespace
}  // namespace talkhead
