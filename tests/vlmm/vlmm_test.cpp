#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "vlmm/vlmm.hpp"

using namespace talkhead;

namespace {
TokenSequence tokens(const std::string& s) {
  TokenSequence out;
  for (char c : s) out.push_back(std::string(1, c));
  return out;
}
VlmmOptions opts(int max_memory, double threshold, int min_count = 1, double min_prob = 0.01) {
  return {max_memory, threshold, min_count, min_prob};
}
}  // namespace

// "aab" repeated: after "a" comes a or b equally; after "aa" always b; after "ba" always a.
TEST(Vlmm, CountsAndSmoothedProbabilitiesOfASmallSuffixTree) {
  Vlmm m = Vlmm::train({tokens("aabaab")}, opts(2, 0.0));
  ASSERT_EQ(m.alphabet(), (std::vector<std::string>{"a", "b"}));
  int a = m.find_state({0}), aa = m.find_state({0, 0}), ba = m.find_state({1, 0});
  ASSERT_GE(a, 0);
  ASSERT_GE(aa, 0);
  ASSERT_GE(ba, 0);
  EXPECT_EQ(m.count(a), 4u);
  EXPECT_EQ(m.count(aa), 2u);
  EXPECT_EQ(m.count(Vlmm::kStart), 6u);
  // a is followed by a (twice) and b (twice): ML 0.5 -> smoothed (1 - 2*0.01)*0.5 + 0.01 = 0.5
  EXPECT_NEAR(m.probability(a, 1), 0.5, 1e-12);
  // aa is followed by b twice: (1 - 0.02)*1 + 0.01 = 0.99 and 0.01 for a
  EXPECT_NEAR(m.probability(aa, 1), 0.99, 1e-12);
  EXPECT_NEAR(m.probability(aa, 0), 0.01, 1e-12);
  // start state: unigram a 4/6, b 2/6
  EXPECT_NEAR(m.probability(Vlmm::kStart, 0), 0.98 * 4 / 6 + 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(m.initial(a), 1.0);
}

TEST(Vlmm, ContextKeptOrPrunedAtChosenThreshold) {
  // gain of "aa" over "a": P(aa) * KL(P(.|aa) || P(.|a)) with P(aa)=2/6,
  // P(.|aa) = (0.01, 0.99), P(.|a) = (0.5, 0.5)
  double kl = 0.01 * std::log(0.01 / 0.5) + 0.99 * std::log(0.99 / 0.5);
  double gain = 2.0 / 6 * kl;
  Vlmm keep = Vlmm::train({tokens("aabaab")}, opts(2, gain * 0.999));
  Vlmm drop = Vlmm::train({tokens("aabaab")}, opts(2, gain * 1.001));
  EXPECT_GE(keep.find_state({0, 0}), 0);
  EXPECT_LT(drop.find_state({0, 0}), 0);
  // min_count removes contexts seen too rarely whatever their gain
  EXPECT_LT(Vlmm::train({tokens("aabaab")}, opts(2, 0.0, 3)).find_state({0, 0}), 0);
}

TEST(Vlmm, PfsaTransitionsAreLongestSuffixStates) {
  Vlmm m = Vlmm::train({tokens("aabaab")}, opts(2, 0.0));
  int a = m.find_state({0}), b = m.find_state({1}), aa = m.find_state({0, 0}), ab = m.find_state({0, 1}),
      ba = m.find_state({1, 0});
  EXPECT_EQ(m.transition(Vlmm::kStart, 0), a);
  EXPECT_EQ(m.transition(a, 0), aa);
  EXPECT_EQ(m.transition(aa, 1), ab);  // "aab" -> longest suffix state "ab"
  EXPECT_EQ(m.transition(ab, 0), ba);
  EXPECT_EQ(m.transition(ba, 0), aa);
  EXPECT_GE(b, 0);
  EXPECT_TRUE(m.has_edge(aa, 1));
  EXPECT_FALSE(m.has_edge(aa, 0));  // "aaa" never seen
}

TEST(Vlmm, ResetOnUnseenContinuation) {
  Vlmm m = Vlmm::train({tokens("aabaab")}, opts(2, 0.0));
  // "aaa": after "aa" there is no edge for a, so memory is forgotten: state "a", not "aa"
  auto states = m.infer_states(tokens("aaa"));
  EXPECT_EQ(m.context_text(states[1]), "a a");
  EXPECT_EQ(m.context_text(states[2]), "a");
  // an unseen token resets to the start state
  auto s2 = m.infer_states(tokens("aza"));
  EXPECT_EQ(s2[1], Vlmm::kStart);
  EXPECT_EQ(m.context_text(s2[2]), "a");
}

TEST(Vlmm, BacktrackedSegmentation) {
  Vlmm m = Vlmm::train({tokens("aabaab")}, opts(2, 0.0));
  // frames a a b a a b: states a, aa, ab, ba, aa, ab; backtrack from the end:
  // [4,6) ab, [2,4) ba, [0,2) aa
  auto seg = m.segment(tokens("aabaab"));
  ASSERT_EQ(seg.size(), 3u);
  EXPECT_EQ(seg[0].start, 0u);
  EXPECT_EQ(seg[0].end, 2u);
  EXPECT_EQ(m.context_text(seg[0].state), "a a");
  EXPECT_EQ(m.context_text(seg[1].state), "b a");
  EXPECT_EQ(m.context_text(seg[2].state), "a b");
}

TEST(Vlmm, TrainingSubsequencesEndAtEachFrame) {
  Vlmm m = Vlmm::train({tokens("aabaab")}, opts(2, 0.0));
  auto subs = m.training_subsequences({tokens("aabaab")});
  int aa = m.find_state({0, 0});
  ASSERT_EQ(subs[aa].size(), 2u);
  EXPECT_EQ(subs[aa][0].start, 0u);
  EXPECT_EQ(subs[aa][0].end, 2u);
  EXPECT_EQ(subs[aa][1].start, 3u);
  std::size_t total = 0;
  for (auto& s : subs) total += s.size();
  EXPECT_EQ(total, 6u);  // one per frame
}

TEST(Vlmm, JsonRoundTripAndBadFiles) {
  Vlmm m = Vlmm::train({tokens("aabaabcab")}, opts(3, 0.0));
  Vlmm back = Vlmm::from_json(m.to_json(), "x.json");
  ASSERT_EQ(back.state_count(), m.state_count());
  for (std::size_t s = 0; s < m.state_count(); ++s) {
    EXPECT_EQ(back.context(s), m.context(s));
    for (int x = 0; x < 3; ++x) EXPECT_DOUBLE_EQ(back.probability(s, x), m.probability(s, x));
  }
  EXPECT_THROW(Vlmm::from_json("", "x"), InputError);
  EXPECT_THROW(Vlmm::from_json("{\"a\": 1}", "x"), InputError);
  EXPECT_THROW(Vlmm::from_json("[1,2]", "x"), InputError);
  std::string text = m.to_json();
  EXPECT_THROW(Vlmm::from_json(text.substr(0, text.size() / 2), "x"), InputError);
  std::string v2 = text;
  v2.replace(v2.find("\"version\": 1"), 12, "\"version\": 2");
  try {
    Vlmm::from_json(v2, "x.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos);
  }
  std::string bad = text;
  bad.replace(bad.find("\"count\": "), 9, "\"count\": -");
  EXPECT_THROW(Vlmm::from_json(bad, "x"), InputError);
}

TEST(Vlmm, OptionsAreValidated) {
  EXPECT_THROW(Vlmm::train({tokens("ab")}, opts(0, 0.0)), InputError);
  EXPECT_THROW(Vlmm::train({tokens("ab")}, opts(2, -1.0)), InputError);
  EXPECT_THROW(Vlmm::train({tokens("ab")}, opts(2, 0.0, 1, 0.6)), InputError);
  EXPECT_THROW(Vlmm::train({{}}, opts(2, 0.0)), InputError);
}

// Random phone-like sequences: tokens repeat for a few frames, with a second-order grammar.
std::vector<TokenSequence> random_sequences(std::mt19937& rng, int n, int len) {
  std::vector<TokenSequence> out;
  std::uniform_int_distribution<int> dur(1, 5), pick(0, 7);
  for (int i = 0; i < n; ++i) {
    TokenSequence s;
    int prev = 0, cur = 1;
    while (static_cast<int>(s.size()) < len) {
      int next = (prev * 3 + cur + pick(rng) % 3) % 8;
      for (int d = dur(rng); d > 0; --d) s.push_back(std::string(1, static_cast<char>('a' + next)));
      prev = cur;
      cur = next;
    }
    s.resize(len);
    out.push_back(s);
  }
  return out;
}

TEST(VlmmProperty, SegmentsCoverEveryFrameOnceWithMatchingTokens) {
  std::mt19937 rng(7);
  auto train = random_sequences(rng, 40, 80);
  auto test = random_sequences(rng, 20, 60);
  test[3][10] = "z";  // an unseen token
  for (double threshold : {0.0, 1e-4, 1e-2}) {
    Vlmm m = Vlmm::train(train, opts(6, threshold, 2));
    for (const auto& seq : test) {
      auto seg = m.segment(seq);
      std::size_t next = 0;
      for (const auto& o : seg) {
        ASSERT_EQ(o.start, next);
        ASSERT_GT(o.end, o.start);
        if (o.state != Vlmm::kStart) {
          ASSERT_EQ(o.end - o.start, m.memory(o.state));
          for (std::size_t k = 0; k < m.memory(o.state); ++k)
            ASSERT_EQ(m.alphabet()[m.context(o.state)[k]], seq[o.start + k]);
        }
        next = o.end;
      }
      ASSERT_EQ(next, seq.size());
    }
  }
}

TEST(VlmmProperty, HeldOutLogLossNeverMuchWorseThanOrderOne) {
  std::mt19937 rng(11);
  auto train = random_sequences(rng, 60, 80);
  auto test = random_sequences(rng, 30, 80);
  Vlmm order1 = Vlmm::train(train, opts(1, 0.0, 1));
  for (double threshold : {1e-4, 1e-3, 1e-2}) {
    Vlmm m = Vlmm::train(train, opts(6, threshold, 2));
    // the smoothing floor bounds what any one prediction can lose
    EXPECT_LE(m.log_loss(test), order1.log_loss(test) + 0.05) << threshold;
  }
}

TEST(VlmmProperty, FewerStatesAtHigherThreshold) {
  std::mt19937 rng(3);
  auto train = random_sequences(rng, 60, 80);
  std::size_t prev = SIZE_MAX;
  for (double threshold : {0.0, 1e-4, 1e-3, 1e-2, 1e-1}) {
    std::size_t n = Vlmm::train(train, opts(6, threshold, 2)).state_count();
    EXPECT_LE(n, prev);
    prev = n;
  }
}
