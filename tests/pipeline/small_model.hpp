// The small model the pipeline tests share: 6 embedded sentences, quick settings, a coarse
// texture. Under CTest the pipeline.small_model fixture trains it once for the whole run and
// every test process loads its file (TALKHEAD_SMALL_MODEL); a test program run by hand trains
// it once per process.
#pragma once
#include <cstdlib>

#include "model/mini_training.hpp"
#include "model/talking_head.hpp"

namespace talkhead::test {

inline TalkingHeadModel train_small_model() {
  const auto [data, media] = mini_training(6);
  TrainOptions o = quick_train_options();
  o.aam.texture_scale = 0.25;
  return TalkingHeadModel::train(data, media, o, Cache());
}

inline const TalkingHeadModel& small_model() {
  static const TalkingHeadModel m = [] {
    if (const char* path = std::getenv("TALKHEAD_SMALL_MODEL")) return TalkingHeadModel::load(path);
    return train_small_model();
  }();
  return m;
}

}  // namespace talkhead::test
