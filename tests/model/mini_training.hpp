// Small training sets for the model tests: the first embedded training sentences, prepared
// without a cache, and settings that train in seconds.
#pragma once
#include <vector>

#include "model/talking_head.hpp"
#include "test_paths.hpp"

namespace talkhead::test {

struct MiniTraining {
  std::vector<SentenceData> data;
  std::vector<std::filesystem::path> media;
};

inline MiniTraining mini_training(std::size_t sentences) {
  Corpus c = scan_corpus(mini_corpus());
  auto train = read_split(mini_corpus() / "splits/train.txt", c);
  train.resize(sentences);
  MiniTraining t;
  t.data = prepare(train, {}, Cache(), false).sentences;
  for (const auto& s : train) t.media.push_back(s.media);
  return t;
}

// Networks of 32 units in two layers for 8 epochs: seconds, not minutes. (After 4 their mouth's
// opening r on a training sentence ranged from -0.01 to 0.54 over three seeds; after 8, from
// 0.34 to 0.70.)
inline void small_networks(MethodOptions& b) {
  for (auto* n : {&b.phone_network, &b.audio_network, &b.stream_network}) {
    n->hidden = 32;
    n->depth = 2;
    n->max_epochs = 8;
  }
  b.sparse_sgpdm_on = true;  // off by default; on here so that it survives the model file's tests
  b.sparse_sgpdm.inducing = 40;
  b.sparse_sgpdm.iterations = 30;
}

// 30 frames per state, 15 optimiser iterations, 2 prototypes per phone, small networks.
inline TrainOptions quick_train_options() {
  TrainOptions o;
  o.max_frames_per_state = 30;
  o.sgpdm.optimise.max_iterations = 15;
  o.prototypes.per_phone = 2;
  small_networks(o.methods);
  return o;
}

}  // namespace talkhead::test
