// The small model the model tests share: 10 embedded sentences, small state models, trained
// once per test process.
#pragma once
#include <filesystem>
#include <vector>

#include "model/talking_head.hpp"
#include "mini_training.hpp"
#include "test_paths.hpp"

namespace talkhead::test {

// A small model trained once for the suite: 10 embedded sentences, small state models.
struct Tiny {
  TalkingHeadModel model;
  TrainReport report;
  std::vector<SentenceData> test;
  std::vector<std::filesystem::path> test_media;
};

inline const Tiny& tiny() {
  static const Tiny t = [] {
    Tiny x;
    Corpus c = scan_corpus(mini_corpus());
    auto train = read_split(mini_corpus() / "splits/train.txt", c);
    train.resize(10);
    auto test = read_split(mini_corpus() / "splits/test.txt", c);
    test.resize(2);
    auto data = prepare(train, {}, Cache(), false).sentences;
    std::vector<std::filesystem::path> media;
    for (const auto& s : train) media.push_back(s.media);
    TrainOptions o;
    o.max_frames_per_state = 40;
    o.sgpdm.optimise.max_iterations = 30;
    o.prototypes.per_phone = 2;
    small_networks(o.methods);
    // Without sgpdm-sparse: on these 10 sentences it converges to a constant face (ACC 0),
    // which the evaluation test would (rightly) fail; its tests use their own data.
    o.methods.sparse_sgpdm_on = false;
    x.model = TalkingHeadModel::train(data, media, o, Cache(), &x.report);
    x.test = prepare(test, {}, Cache(), false).sentences;
    for (const auto& s : test) x.test_media.push_back(s.media);
    return x;
  }();
  return t;
}

}  // namespace talkhead::test
