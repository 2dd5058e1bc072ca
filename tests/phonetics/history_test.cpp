// A sentence's labels depend on the sentence alone: not on what the same aligner or recogniser
// decoded before it. Each sentence is labelled by a fresh Labeler and by one Labeler
// that has already labelled the other sentences, in two orders; all three must agree exactly.
#include <gtest/gtest.h>

#include <algorithm>

#include "corpus/corpus.hpp"
#include "corpus/labels.hpp"
#include "media/media.hpp"
#include "phonetics/labeler.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

struct Item {
  Audio audio;
  LabelSource source;
  std::string origin;
};

std::vector<Item> mini_items(LabelSource::Kind kind, std::size_t count) {
  Corpus c = scan_corpus(test::mini_corpus());
  std::vector<Item> items;
  for (const auto& s : c.sentences) {
    if (items.size() == count) break;
    if (!s.align) continue;
    Item it{decode_audio(s.media, 16000), {kind, ""}, s.media.string()};
    if (kind == LabelSource::Kind::align) it.source.value = s.align->string();
    if (kind == LabelSource::Kind::transcript) {
      std::string text;
      for (const auto& w : read_grid_align(*s.align))
        if (w.label != "sil" && w.label != "sp") text += w.label + " ";
      it.source.value = text;
    }
    items.push_back(std::move(it));
  }
  return items;
}

std::string text_of(const PhoneAlignment& a) {
  std::string out;
  for (const auto& p : a)
    out += std::to_string(p.start) + " " + std::to_string(p.end) + " " + p.phone + " " + p.word + "\n";
  return out;
}

// Labels of every item by a fresh Labeler each, and by one shared Labeler in the given order.
void expect_history_free(LabelSource::Kind kind, std::size_t count) {
  auto items = mini_items(kind, count);
  ASSERT_EQ(items.size(), count);
  std::vector<std::string> fresh;
  for (const auto& it : items) fresh.push_back(text_of(Labeler().label(it.audio, it.source, it.origin)));
  std::vector<std::size_t> order(items.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (int pass = 0; pass < 2; ++pass) {
    Labeler shared;
    for (std::size_t i : order) {
      EXPECT_EQ(text_of(shared.label(items[i].audio, items[i].source, items[i].origin)), fresh[i])
          << items[i].origin << " (pass " << pass << ")";
    }
    std::reverse(order.begin(), order.end());
  }
}

}  // namespace

TEST(LabelHistory, AlignmentFromWordTimingsDependsOnTheSentenceAlone) {
  expect_history_free(LabelSource::Kind::align, 20);
}

TEST(LabelHistory, TranscriptAlignmentDependsOnTheSentenceAlone) {
  expect_history_free(LabelSource::Kind::transcript, 8);
}

TEST(LabelHistory, RecognitionDependsOnTheSentenceAlone) {
  expect_history_free(LabelSource::Kind::recognize, 8);
}
