#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "audio/features.hpp"
#include "audio/mfcc.hpp"
#include "audio/mfcc_stream.hpp"
#include "audio/voice_shift.hpp"
#include "core/error.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(Mfcc, OneFramePerVideoFrameOnRealGridFiles) {
  Mfcc mfcc;
  FeatureMatrix f = mfcc_of_media(test::mini_video("bbaf3s"), mfcc);
  EXPECT_EQ(f.rows(), 75);
  EXPECT_EQ(f.cols(), 20);
  EXPECT_TRUE(f.allFinite());
  EXPECT_EQ(mfcc_of_media(test::mini_video("lrae3s"), mfcc).rows(), 74);
}

TEST(Mfcc, EnergyRisesFromLeadingSilenceToSpeech) {
  // bbaf3s: silence until 0.71 s ("bin" starts at frame 17.75), speech after.
  FeatureMatrix f = mfcc_of_media(test::mini_video("bbaf3s"), Mfcc());
  double silence = f.block(2, 0, 10, 1).mean(), speech = f.block(20, 0, 20, 1).mean();
  EXPECT_GT(speech, silence + 2.0);
}

TEST(Mfcc, PureToneMatchesMelFilterPosition) {
  // A 1 kHz tone: c0 constant over frames; cepstra identical for all interior frames.
  Audio a;
  a.sample_rate = 16000;
  for (int i = 0; i < 16000; ++i) a.samples.push_back(0.5f * std::sin(2 * M_PI * 1000.0 * i / 16000.0));
  FeatureMatrix f = Mfcc().compute(a, 25, "tone");
  ASSERT_EQ(f.rows(), 25);
  for (int k = 2; k < 23; ++k) EXPECT_NEAR((f.row(k) - f.row(12)).norm(), 0.0, 1e-2) << k;
}

TEST(Mfcc, AFrequencyWarpAboveOneReadsFrequenciesLowerAndBelowOneHigher) {
  auto tone = [](double hz) {
    Audio a;
    a.sample_rate = 16000;
    for (int i = 0; i < 16000; ++i) a.samples.push_back(0.5f * std::sin(2 * M_PI * hz * i / 16000.0));
    return a;
  };
  // The cepstra of the middle frame without c0 (the filters' widths change with the warp).
  auto shape = [](const FeatureMatrix& f) { return Eigen::RowVectorXd(f.row(12).tail(19)); };
  // The unwarped tone, on a 10 Hz grid, whose cepstra are nearest those of 1250 Hz read so warped.
  auto read_as = [&](double warp) {
    MfccOptions o;
    o.frequency_warp = warp;
    const Eigen::RowVectorXd x = shape(Mfcc(o).compute(tone(1250), 25, "tone"));
    double nearest = 0, distance = 1e300;
    for (double hz = 500; hz <= 2500; hz += 10)
      if (const double d = (x - shape(Mfcc().compute(tone(hz), 25, "tone"))).norm(); d < distance) {
        distance = d;
        nearest = hz;
      }
    return nearest;
  };
  EXPECT_EQ(read_as(1.0), 1250);
  // sphinxbase keeps the last warp it parsed in globals: the same warp again after an unwarped
  // front end is still the warp (it once came out unwarped).
  {
    MfccOptions o;
    o.frequency_warp = 1.25;
    const FeatureMatrix first = Mfcc(o).compute(tone(1250), 25, "tone");
    const FeatureMatrix plain = Mfcc().compute(tone(1250), 25, "tone");
    const FeatureMatrix again = Mfcc(o).compute(tone(1250), 25, "tone");
    EXPECT_EQ((again - first).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT((plain - first).cwiseAbs().maxCoeff(), 0.1);
  }
  // The band's edges stay where they are, so a tone inside it moves by less than the factor.
  const double lower = read_as(1.25), higher = read_as(0.8);
  EXPECT_LT(lower, 1210);
  EXPECT_GT(lower, 1000);
  EXPECT_GT(higher, 1290);
  EXPECT_LT(higher, 1562);
  MfccOptions warped;
  warped.frequency_warp = 1.25;
  EXPECT_NE(Mfcc(warped).settings_key(), Mfcc().settings_key());
  MfccOptions unwarped;
  unwarped.frequency_warp = 1.0;
  EXPECT_EQ(Mfcc(unwarped).settings_key(), Mfcc().settings_key());
  for (double bad : {0.3, 2.5, std::nan("")}) {
    warped.frequency_warp = bad;
    EXPECT_THROW(Mfcc{warped}, InputError) << bad;
  }
}

TEST(Mfcc, CepstralMeanNormalisationZeroesTheMean) {
  MfccOptions o;
  o.cepstral_mean_norm = true;
  FeatureMatrix f = mfcc_of_media(test::mini_video("bbaf3s"), Mfcc(o));
  EXPECT_LT(f.colwise().mean().cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Mfcc, WithoutC0ReturnsC1Onwards) {
  MfccOptions o;
  o.include_c0 = false;
  FeatureMatrix with = mfcc_of_media(test::mini_video("bbaf3s"), Mfcc());
  FeatureMatrix without = mfcc_of_media(test::mini_video("bbaf3s"), Mfcc(o));
  EXPECT_NEAR((with.block(0, 1, 75, 19) - without.block(0, 0, 75, 19)).norm(), 0.0, 1e-6);
}

TEST(Mfcc, BadInputsAreErrors) {
  Audio silent;
  silent.samples.assign(48000, 0.0f);
  EXPECT_THROW(Mfcc().compute(silent, 75, "silent"), InputError);
  Audio shorter;
  shorter.samples.assign(8000, 0.1f);
  EXPECT_THROW(Mfcc().compute(shorter, 75, "short"), InputError);
  MfccOptions o;
  o.num_ceps = 0;
  EXPECT_THROW(Mfcc{o}, InputError);
  o = {};
  o.high_hz = 9000;
  EXPECT_THROW(Mfcc{o}, InputError);
}

TEST(FeatureCsv, RoundTripAndBadTables) {
  auto dir = test::temp_dir("audio");
  FeatureMatrix f = FeatureMatrix::Random(5, 3);
  write_feature_csv(dir / "f.csv", f, "c");
  FeatureMatrix g = read_feature_csv(dir / "f.csv");
  EXPECT_NEAR((f - g).norm(), 0.0, 1e-6);
  auto put = [&](const std::string& text) {
    std::ofstream(dir / "bad.csv") << text;
    return dir / "bad.csv";
  };
  EXPECT_THROW(read_feature_csv(put("")), InputError);
  EXPECT_THROW(read_feature_csv(put("c0,c1\n1,2\n3\n")), InputError);
  EXPECT_THROW(read_feature_csv(put("1,2\n3,x\n")), InputError);
  EXPECT_THROW(read_feature_csv(put("1,nan\n")), InputError);
  EXPECT_THROW(read_feature_csv(put("c0,c1\n")), InputError);
}

TEST(MfccStream, EqualsTheWholeComputationForAnyPieceSize) {
  const Audio audio = decode_audio(test::mini_corpus() / "video" / "bbaf3s.mpg", 16000);
  const Mfcc mfcc;
  const FeatureMatrix whole = mfcc.compute(audio, mfcc.frames_for(audio), "bbaf3s");
  for (std::size_t piece : {std::size_t{1}, std::size_t{160}, std::size_t{4000}, audio.samples.size()}) {
    SCOPED_TRACE(piece);
    MfccStream stream;
    FeatureMatrix rows(0, whole.cols());
    auto append = [&](const FeatureMatrix& m) {
      rows.conservativeResize(rows.rows() + m.rows(), Eigen::NoChange);
      rows.bottomRows(m.rows()) = m;
    };
    for (std::size_t at = 0; at < audio.samples.size(); at += piece) {
      const std::size_t n = std::min(piece, audio.samples.size() - at);
      append(stream.push(audio.samples.data() + at, n));
      // A row comes as soon as its window is complete: lookahead_samples() after its frame's end.
      const std::size_t heard = at + n;
      EXPECT_LE(stream.rows(), (heard >= stream.lookahead_samples() ? heard - stream.lookahead_samples() : 0) / 640);
      EXPECT_GE(stream.rows() + 1, heard >= stream.lookahead_samples() + 640 ? (heard - stream.lookahead_samples()) / 640 : 0);
    }
    append(stream.finish());
    ASSERT_EQ(rows.rows(), whole.rows());
    EXPECT_EQ((rows - whole).cwiseAbs().maxCoeff(), 0.0);
  }
  // Short audio (less than a window) and silence.
  Audio shortest;
  shortest.samples.assign(audio.samples.begin() + 20000, audio.samples.begin() + 20500);
  MfccStream s;
  s.push(shortest.samples.data(), shortest.samples.size());
  const FeatureMatrix tail = s.finish();
  EXPECT_EQ((tail - mfcc.compute(shortest, 1, "short")).cwiseAbs().maxCoeff(), 0.0);
  MfccStream silent;
  std::vector<float> zeros(16000, 0.0f);
  silent.push(zeros.data(), zeros.size());
  EXPECT_THROW(silent.finish(), InputError);
  EXPECT_THROW(MfccStream().finish(), InputError);
}

namespace {
// A vowel-like sound: harmonics of f0 under one resonance at `formant` Hz.
Audio vowel(double f0, double formant) {
  Audio a;
  a.sample_rate = 16000;
  for (int i = 0; i < 16000; ++i) {
    double s = 0;
    for (double h = f0; h < 7000; h += f0) s += std::exp(-std::pow((h - formant) / 150.0, 2)) * std::sin(2 * M_PI * h * i / 16000.0);
    a.samples.push_back(static_cast<float>(0.2 * s));
  }
  return a;
}
// The frequency of the strongest spectral component of samples [from, from + 4096).
double peak_hz(const Audio& a, std::size_t from) {
  double best = 0, best_hz = 0;
  for (double hz = 100; hz < 4000; hz += 5) {
    double re = 0, im = 0;
    for (std::size_t i = from; i < from + 4096; ++i) {
      re += a.samples[i] * std::cos(2 * M_PI * hz * i / 16000.0);
      im += a.samples[i] * std::sin(2 * M_PI * hz * i / 16000.0);
    }
    if (re * re + im * im > best) best = re * re + im * im, best_hz = hz;
  }
  return best_hz;
}
}  // namespace

TEST(VoiceShift, MovesTheResonanceByItsFormantShiftAndKeepsTheLength) {
  // f0 = 125 Hz under a resonance at 1000 Hz: the strongest harmonic is 1000 Hz. Formants up
  // 3 semitones (x1.189): it moves to the harmonic nearest 1189 Hz (1125 or 1250); the pitch
  // kept, the harmonics stay multiples of 125 Hz.
  const Audio a = vowel(125, 1000);
  EXPECT_NEAR(peak_hz(a, 6000), 1000, 10);
  const Audio up = shift_voice(a, VoiceShift::parse("0:3"));
  ASSERT_EQ(up.samples.size(), a.samples.size());
  EXPECT_EQ(up.sample_rate, a.sample_rate);
  const double moved = peak_hz(up, 6000);
  EXPECT_GT(moved, 1100);
  EXPECT_LT(moved, 1275);
  EXPECT_NEAR(std::fmod(moved + 20, 125.0), 20, 20) << moved;  // on a harmonic of 125 Hz
  // Pitch shifts keep the resonance near 1000 Hz: +7 semitones (f0 187.3 Hz) its strongest
  // harmonic is the 5th or 6th (937 or 1124 Hz), -5 (f0 93.6 Hz) the 10th or 11th (936 or
  // 1030 Hz); were the formants moved with the pitch, +7 would put it near 1498 Hz. Formants
  // +3 from the original (1189 Hz) with the pitch +7: the 6th or 7th (1124 or 1311 Hz), not
  // near 1782 Hz (+10).
  for (const char* kept : {"7:0", "-5:0"}) {
    const double hz = peak_hz(shift_voice(a, VoiceShift::parse(kept)), 6000);
    EXPECT_GT(hz, 900) << kept;
    EXPECT_LT(hz, 1150) << kept;
  }
  const double both = peak_hz(shift_voice(a, VoiceShift::parse("7:3")), 6000);
  EXPECT_GT(both, 1100);
  EXPECT_LT(both, 1330);
  // The same samples every time; no shift is the input.
  EXPECT_EQ(shift_voice(a, VoiceShift::parse("0:3")).samples, up.samples);
  EXPECT_EQ(shift_voice(a, {}).samples, a.samples);
}

TEST(VoiceShift, TextRoundTripsAndBadShiftsAreOptionErrors) {
  EXPECT_EQ(VoiceShift::parse("7:3").text(), "7:3");
  EXPECT_EQ(VoiceShift::parse("-3:-2").pitch_semitones, -3);
  for (const char* bad : {"7", "7:", "a:b", "7:3:1", "17:0", "0:-17", "7;3"})
    EXPECT_THROW(VoiceShift::parse(bad), InputError) << bad;
}
