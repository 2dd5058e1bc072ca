#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "frontend/frontend.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {
SentenceFiles mini(const std::string& name) {
  Corpus c = scan_corpus(test::mini_corpus());
  return *c.find(name);
}
}  // namespace

TEST(FrontEnd, OneFeatureRowAndLabelPerVideoFrame) {
  FrontEnd fe({}, Cache());
  auto d = fe.sentence(mini("lrae3s"));
  EXPECT_EQ(d.frames, 74u);
  EXPECT_EQ(d.audio.rows(), 74);
  EXPECT_EQ(d.audio.cols(), 20);
  ASSERT_EQ(d.labels.size(), 74u);
  EXPECT_EQ(d.label_source, "align");
  EXPECT_EQ(d.labels.front().phone, "SIL");
  bool speech = false;
  for (const auto& l : d.labels) speech |= l.phone != "SIL";
  EXPECT_TRUE(speech);
}

TEST(FrontEnd, SecondRunComesFromTheCacheUnchanged) {
  Cache cache(test::temp_dir("frontend-cache"));
  FrontEnd first({}, cache);
  auto a = first.sentence(mini("bbaf3s"));
  EXPECT_EQ(first.cache_hits(), 0u);
  FrontEnd second({}, cache);
  auto b = second.sentence(mini("bbaf3s"));
  EXPECT_EQ(second.cache_hits(), 1u);
  EXPECT_EQ(a.audio, b.audio);  // bit for bit
  ASSERT_EQ(a.labels.size(), b.labels.size());
  for (std::size_t k = 0; k < a.labels.size(); ++k) EXPECT_EQ(a.labels[k].phone, b.labels[k].phone);
  // Other settings are another entry.
  FrontEndOptions o;
  o.mfcc.num_ceps = 13;
  FrontEnd third(o, cache);
  EXPECT_EQ(third.sentence(mini("bbaf3s")).audio.cols(), 13);
  EXPECT_EQ(third.cache_hits(), 0u);
}

TEST(FrontEnd, OtherVoicesAreTheMfccOfTheShiftedAudioCachedApartFromTheLabels) {
  Cache cache(test::temp_dir("frontend-voices"));
  FrontEnd plain({}, cache);
  const SentenceData own = plain.sentence(mini("bbaf3s"));
  EXPECT_TRUE(own.other_voices.empty());
  const std::vector<VoiceShift> shifts = {VoiceShift::parse("7:3"), VoiceShift::parse("-3:-2")};
  const Audio audio = decode_audio(mini("bbaf3s").media);
  std::vector<FeatureMatrix> made(2);
  // A one-utterance file is made in the one voice voice_of() chooses for it: each of the two,
  // for seeds that choose it.
  for (std::uint64_t seed = 1; made[0].size() == 0 || made[1].size() == 0; ++seed) {
    ASSERT_LT(seed, 64u) << "no seed chose both voices";
    const std::size_t v = voice_of("bbaf3s", seed, 2);
    if (made[v].size()) continue;
    FrontEndOptions o;
    o.voice_shifts = shifts;
    o.voice_seed = seed;
    FrontEnd voicing(o, cache);
    const SentenceData d = voicing.sentence(mini("bbaf3s"));
    EXPECT_EQ(voicing.cache_hits(), 1u);  // the sentence's own entry serves the voices too
    EXPECT_EQ(d.audio, own.audio);
    ASSERT_EQ(d.other_voices.size(), 1u);
    EXPECT_EQ(d.other_voices[0], Mfcc().compute(shift_voice(audio, shifts[v]), d.frames, "x")) << v;
    made[v] = d.other_voices[0];
    // Again from the cache, bit for bit; and through a task's bytes.
    FrontEnd again(o, cache);
    EXPECT_EQ(again.sentence(mini("bbaf3s")).other_voices, d.other_voices);
    PreparedSplit p;
    p.sentences = {d};
    p.media = {mini("bbaf3s").media};
    p.positions = {0};
    const PreparedSplit back = deserialise_prepared(serialise(p), "x");
    ASSERT_EQ(back.sentences.size(), 1u);
    EXPECT_EQ(back.sentences[0].other_voices, d.other_voices);
  }
  EXPECT_NE(made[0], made[1]);
  EXPECT_NE(made[0], own.audio);
}

TEST(FrontEnd, SerialisationRejectsDamage) {
  FrontEnd fe({}, Cache());
  auto text = serialise(fe.sentence(mini("bbaf3s")));
  EXPECT_EQ(serialise(deserialise(text, "x")), text);
  EXPECT_THROW(deserialise(text.substr(0, text.size() / 2), "x"), InputError);
  EXPECT_THROW(deserialise("garbage", "x"), InputError);
  // A 38-byte entry whose header asks for 9,999,999 x 45 values is refused before allocating.
  try {
    deserialise("talkhead-sentence 1\n\xff\xff\n9999999 45 align\n", "tiny.entry");
    ADD_FAILURE() << "read an entry claiming more frames than it holds";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("claims more frames"), std::string::npos) << e.what();
  }
}

TEST(FrontEnd, PrepareSkipsBadSentencesOnlyWhenAsked) {
  auto dir = test::temp_dir("frontend-bad");
  std::filesystem::create_directories(dir / "video");
  std::filesystem::create_directories(dir / "align");
  std::filesystem::copy_file(test::mini_video("bbaf3s"), dir / "video" / "good.mpg");
  std::filesystem::copy_file(test::mini_corpus() / "align" / "bbaf3s.align", dir / "align" / "good.align");
  std::filesystem::copy_file(test::mini_video("bbaf3s"), dir / "video" / "bad.mpg");
  std::ofstream(dir / "align" / "bad.align") << "0 17750 sil\n17750 22500 blorptastic\n";
  Corpus c = scan_corpus(dir);
  EXPECT_THROW(prepare(c.sentences, {}, Cache(), false), InputError);
  auto report = prepare(c.sentences, {}, Cache(), true);
  ASSERT_EQ(report.sentences.size(), 1u);
  EXPECT_EQ(report.sentences[0].name, "good");
  ASSERT_EQ(report.skipped.size(), 1u);
  EXPECT_NE(report.skipped[0].find("blorptastic"), std::string::npos);
}
