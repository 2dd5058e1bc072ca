// The AAM the visual tests share: built on 12 embedded training sentences, once per process.
#pragma once
#include "frontend/visual.hpp"
#include "test_paths.hpp"

namespace talkhead::test {

// Built on 12 embedded training sentences, 2 frames per phone.
struct MiniAam {
  AppearanceModel aam;
  std::vector<SentenceData> data;
  AamBuildReport report;
};

inline const MiniAam& mini_aam() {
  static const MiniAam m = [] {
    MiniAam out;
    Corpus c = scan_corpus(mini_corpus());
    std::vector<SentenceFiles> train(c.sentences.begin(), c.sentences.begin() + 12);
    out.data = prepare(train, {}, Cache(), false).sentences;
    std::vector<std::filesystem::path> media;
    for (const auto& s : train) media.push_back(s.media);
    PrototypeOptions po;
    po.per_phone = 2;
    out.aam = build_appearance_model(media, select_prototypes(out.data, po), {}, &out.report);
    return out;
  }();
  return m;
}

}  // namespace talkhead::test
