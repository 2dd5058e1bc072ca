// The small model the pipeline tests share: 6 embedded sentences, quick settings, a coarse
// texture; trained once per test process.
#pragma once
#include "model/mini_training.hpp"
#include "model/talking_head.hpp"

namespace talkhead::test {

inline const TalkingHeadModel& small_model() {
  static const TalkingHeadModel m = [] {
    const auto [data, media] = mini_training(6);
    TrainOptions o = quick_train_options();
    o.aam.texture_scale = 0.25;
    return TalkingHeadModel::train(data, media, o, Cache());
  }();
  return m;
}

}  // namespace talkhead::test
