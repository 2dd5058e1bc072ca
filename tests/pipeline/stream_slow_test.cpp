// A stream from a model of all 68 points (trains its own model: slow).
#include <gtest/gtest.h>

#include "media/media.hpp"
#include "model/mini_training.hpp"
#include "pipeline/stream.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(Stream, AModelOfAll68PointsStreamsAll68) {
  const auto [data, media] = test::mini_training(4);
  TrainOptions o = test::quick_train_options();
  o.aam.texture_scale = 0.25;
  o.aam.points = PointSet::all68();
  const TalkingHeadModel all = TalkingHeadModel::train(data, media, o, Cache());
  const Audio audio = decode_audio(test::mini_corpus() / "video" / "bbaf3s.mpg", 16000);
  StreamAnimator s(all);
  auto frames = s.push(audio.samples.data(), audio.samples.size());
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(s.landmark_ids().size(), 68u);
  EXPECT_EQ(frames[0].landmarks.size(), 136);
}
