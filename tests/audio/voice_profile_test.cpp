#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "audio/mfcc.hpp"
#include "audio/voice_profile.hpp"
#include "audio/voice_shift.hpp"
#include "core/error.hpp"
#include "corpus/labels.hpp"
#include "media/media.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

Eigen::MatrixXd gaussian_frames(Eigen::Index n, Eigen::Index d, double shift, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> z;
  Eigen::MatrixXd m(n, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < d; ++j) m(i, j) = z(rng) * (1 + j) + (j == 0 ? shift : 0.0);
  return m;
}

// The speech frames (inside words of its GRID alignment) of a sentence's MFCC.
Eigen::MatrixXd speech_of(const std::string& name, const FeatureMatrix& mfcc) {
  const auto words = labels_per_frame(read_grid_align(test::mini_corpus() / "align" / (name + ".align")),
                                      static_cast<std::size_t>(mfcc.rows()), 25, "sil");
  std::vector<Eigen::Index> rows;
  for (std::size_t t = 0; t < words.size(); ++t)
    if (words[t] != "sil" && words[t] != "sp") rows.push_back(static_cast<Eigen::Index>(t));
  return mfcc(rows, Eigen::all);
}

std::vector<std::string> split_names(const std::string& split) {
  std::ifstream in(test::mini_corpus() / "splits" / split);
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) names.push_back(line);
  return names;
}

}  // namespace

TEST(VoiceProfile, TheDistanceIsTheRootMeanSquareToTheNearestFramesInWhitenedUnits) {
  // Frames 0..99 in one dimension: variance 841.67 (n - 1), so a query at 50 has its five
  // nearest at squared whitened distances 0, 1, 1, 4, 4 over that variance.
  Eigen::MatrixXd line(100, 1);
  for (int i = 0; i < 100; ++i) line(i, 0) = i;
  const VoiceProfile p = VoiceProfile::build(line);
  const double variance = 100.0 * 101.0 / 12.0;  // of 0..99, with the n - 1 denominator: n (n + 1) / 12
  const Eigen::MatrixXd query = Eigen::MatrixXd::Constant(30, 1, 50.0);
  ASSERT_TRUE(p.distance(query));
  EXPECT_NEAR(*p.distance(query), std::sqrt(2.0 / variance), 1e-9);
  EXPECT_FALSE(p.ratio(query));  // not calibrated yet
  EXPECT_FALSE(p.distance(Eigen::MatrixXd::Constant(VoiceProfile::kMinFrames - 1, 1, 50.0)));  // too little speech
  EXPECT_THROW(p.distance(Eigen::MatrixXd::Zero(30, 2)), std::invalid_argument);
}

TEST(VoiceProfile, TheSpeakersUnseenFramesLieNearOneAndAShiftedSetFarAboveTheMargin) {
  const VoiceProfile base = VoiceProfile::build(gaussian_frames(6000, 6, 0, 1));
  VoiceProfile p = base;
  std::vector<Eigen::MatrixXd> held_out;
  for (unsigned s = 0; s < 10; ++s) held_out.push_back(gaussian_frames(200, 6, 0, 100 + s));
  p.calibrate(held_out);
  ASSERT_TRUE(p.calibrated());
  for (unsigned s = 0; s < 5; ++s) {
    const double own = *p.ratio(gaussian_frames(200, 6, 0, 200 + s));
    EXPECT_GT(own, 0.95) << own;
    EXPECT_LT(own, 1.05) << own;
    EXPECT_FALSE(p.is_foreign(own));
    const double shifted = *p.ratio(gaussian_frames(200, 6, 2.0, 300 + s));  // two sd along one axis
    EXPECT_GT(shifted, VoiceProfile::kForeignRatio + 0.1) << shifted;  // clearly foreign (about 1.3)
  }
  // Whitened: a coefficient in other units (scaled by 40) judges alike.
  auto scaled = [](Eigen::MatrixXd m) {
    m.col(2) *= 40;
    return m;
  };
  VoiceProfile q = VoiceProfile::build(scaled(gaussian_frames(6000, 6, 0, 1)));
  std::vector<Eigen::MatrixXd> scaled_held_out;
  for (const auto& h : held_out) scaled_held_out.push_back(scaled(h));
  q.calibrate(scaled_held_out);
  const Eigen::MatrixXd probe = gaussian_frames(60, 6, 1.0, 400);
  EXPECT_NEAR(*q.ratio(scaled(probe)), *p.ratio(probe), 1e-6);
  // Nothing long enough to calibrate on.
  VoiceProfile r = base;
  EXPECT_THROW(r.calibrate({gaussian_frames(10, 6, 0, 5)}), std::invalid_argument);
}

TEST(VoiceProfile, ReadsBackWhatItWroteAndRefusesADamagedRecord) {
  VoiceProfile p = VoiceProfile::build(gaussian_frames(5000, 4, 0, 2));
  EXPECT_THROW(p.calibrate({gaussian_frames(80, 4, 0, 3)}, 1.0), std::invalid_argument);  // a margin of nothing
  p.calibrate({gaussian_frames(80, 4, 0, 3), gaussian_frames(80, 4, 0, 4)}, VoiceProfile::kForeignRatioLearntVoices);
  EXPECT_FALSE(p.is_foreign(1.3));  // past the own-voice margin, inside the learnt voices' one
  EXPECT_TRUE(p.is_foreign(1.6));
  BinaryWriter w;
  p.write(w);
  BinaryReader r(w.bytes(), 0, w.bytes().size(), "test", "voice");
  const VoiceProfile back = VoiceProfile::read(r);
  EXPECT_TRUE(r.at_end());
  const Eigen::MatrixXd probe = gaussian_frames(50, 4, 0.5, 9);
  EXPECT_EQ(*back.ratio(probe), *p.ratio(probe));
  EXPECT_EQ(back.own_median(), p.own_median());
  EXPECT_EQ(back.foreign_above(), VoiceProfile::kForeignRatioLearntVoices);

  BinaryWriter none;
  VoiceProfile().write(none);
  BinaryReader rn(none.bytes(), 0, none.bytes().size(), "test", "voice");
  EXPECT_TRUE(VoiceProfile::read(rn).empty());
  std::string judged_empty = none.bytes();  // an empty profile with a median
  const double one = 1;
  std::memcpy(judged_empty.data() + judged_empty.size() - 16, &one, 8);
  BinaryReader re(judged_empty, 0, judged_empty.size(), "test", "voice");
  EXPECT_THROW(VoiceProfile::read(re), InputError);

  // Damaged records, each refused: the layout is the mean (2 sizes, 4 doubles), the whitening
  // (2 sizes, 16 doubles, column-major), the sample (2 sizes, rows x 4), the median, the margin.
  const std::string good = w.bytes();
  const std::size_t whiten = 16 + 4 * 8 + 16, sample = whiten + 16 * 8;
  const std::size_t median = good.size() - 16, margin = good.size() - 8;
  auto refused = [&](std::size_t at, double value, const char* what) {
    std::string bad = good;
    std::memcpy(bad.data() + at, &value, 8);
    BinaryReader rb(bad, 0, bad.size(), "test", "voice");
    EXPECT_THROW(VoiceProfile::read(rb), InputError) << what;
  };
  refused(whiten + 4 * 8, 0.5, "the whitening's upper triangle not zero");  // entry (0, 1)
  refused(whiten, -1.0, "a whitening diagonal not positive");
  refused(sample + 16, 1e200, "a sample value whose square overflows");
  refused(median, 1e-9, "a median no held-out speech gives");
  refused(margin, 1.0, "a margin of nothing");
  refused(margin, 1e3, "a margin no voice reaches");
  BinaryWriter wide;  // a sample one column wider than the mean and the whitening
  wide.put_bytes(std::string_view(good).substr(0, sample));
  wide.put_matrix(Eigen::MatrixXd::Zero(10, 5));
  wide.put<double>(p.own_median());
  wide.put<double>(p.foreign_above());
  BinaryReader rw(wide.bytes(), 0, wide.bytes().size(), "test", "voice");
  EXPECT_THROW(VoiceProfile::read(rw), InputError);
}

TEST(VoiceProfile, ALongUtteranceIsJudgedOnAnEvenThinningOfItsFrames) {
  Eigen::MatrixXd line(100, 1);
  for (int i = 0; i < 100; ++i) line(i, 0) = i;
  const VoiceProfile p = VoiceProfile::build(line);
  // Twice kMaxJudgedFrames frames: rows i * n / k are the even ones (at 50), the odd ones far.
  const auto n = static_cast<Eigen::Index>(2 * VoiceProfile::kMaxJudgedFrames);
  Eigen::MatrixXd frames(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) frames(i, 0) = i % 2 ? 1e4 : 50.0;
  EXPECT_NEAR(*p.distance(frames), *p.distance(Eigen::MatrixXd::Constant(30, 1, 50.0)), 1e-12);
}

TEST(VoiceProfile, OnTheEmbeddedCorpusAHigherVoiceOfTheSpeakerIsForeignAndHisOwnIsNot) {
  const Mfcc mfcc;
  auto frames_of = [&](const std::string& name, const VoiceShift* shift) {
    Audio audio = decode_audio(test::mini_video(name), 16000);
    if (shift) audio = shift_voice(audio, *shift);
    return speech_of(name, mfcc.compute(audio, mfcc.frames_for(audio), name));
  };
  std::vector<Eigen::MatrixXd> parts;
  Eigen::Index rows = 0;
  for (const auto& name : split_names("train.txt")) {
    parts.push_back(frames_of(name, nullptr));
    rows += parts.back().rows();
  }
  Eigen::MatrixXd speaker(rows, parts[0].cols());
  for (Eigen::Index at = 0; const auto& p : parts) {
    speaker.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  VoiceProfile profile = VoiceProfile::build(speaker);
  const auto test = split_names("test.txt");
  std::vector<Eigen::MatrixXd> calibration;
  for (std::size_t i = 0; i < 5; ++i) calibration.push_back(frames_of(test[i], nullptr));
  profile.calibrate(calibration);
  const VoiceShift female = VoiceShift::parse("7:3");
  for (std::size_t i = 5; i < test.size(); ++i) {
    SCOPED_TRACE(test[i]);
    const double own = *profile.ratio(frames_of(test[i], nullptr));
    const double higher = *profile.ratio(frames_of(test[i], &female));
    EXPECT_FALSE(profile.is_foreign(own)) << own;
    EXPECT_TRUE(profile.is_foreign(higher)) << higher;
  }
}
