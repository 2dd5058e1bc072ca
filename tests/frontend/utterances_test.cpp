// Long recordings cut into utterances at pauses: spans with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "frontend/coverage.hpp"
#include "frontend/utterances.hpp"

using namespace talkhead;

namespace {

// Labels from runs: each pair is (phone, frames).
std::vector<FrameLabel> runs(const std::vector<std::pair<std::string, std::size_t>>& parts) {
  std::vector<FrameLabel> out;
  for (const auto& [phone, n] : parts)
    for (std::size_t k = 0; k < n; ++k) out.push_back({phone, phone == "SIL" ? "" : "w"});
  return out;
}

}  // namespace

TEST(Utterances, AFileOfTenSecondsOrLessIsOne) {
  const auto labels = runs({{"SIL", 20}, {"AA", 60}, {"SIL", 30}, {"B", 60}, {"SIL", 20}});  // 190 frames
  const auto spans = utterance_spans(labels);
  ASSERT_EQ(spans.size(), 1u);
  EXPECT_EQ(spans[0].first, 0u);
  EXPECT_EQ(spans[0].frames, 190u);
  EXPECT_TRUE(utterance_spans({}).empty());
}

TEST(Utterances, ALongTakeIsCutInTheMiddleOfItsPauses) {
  // Speech 100, a pause of 10 at 100 (cut at 105), speech 100, a 3-frame gap (too short),
  // speech 100, a pause of 20 at 313 (cut at 323), speech 80, silence ending the take (no cut).
  const auto labels = runs({{"AA", 100}, {"SIL", 10}, {"B", 100}, {"SIL", 3}, {"C", 100}, {"SIL", 20}, {"D", 80}, {"SIL", 10}});
  const auto spans = utterance_spans(labels);
  ASSERT_EQ(spans.size(), 3u);
  EXPECT_EQ(spans[0].first, 0u);
  EXPECT_EQ(spans[0].frames, 105u);
  EXPECT_EQ(spans[1].first, 105u);
  EXPECT_EQ(spans[2].first, 323u);
  EXPECT_EQ(spans[2].first + spans[2].frames, labels.size());
  EXPECT_EQ(spans[1].first + spans[1].frames, spans[2].first);
}

TEST(Utterances, CutsTooCloseToTheLastOrTheEndAreSkipped) {
  // Pauses every 30 frames of speech: a cut only once 50 frames have passed since the last.
  std::vector<std::pair<std::string, std::size_t>> parts;
  for (int k = 0; k < 12; ++k) parts.insert(parts.end(), {{"AA", 30}, {"SIL", 6}});
  const auto labels = runs(parts);  // 432 frames; the last pause ends the take (no cut there)
  const auto spans = utterance_spans(labels);
  ASSERT_GE(spans.size(), 2u);
  std::size_t covered = 0;
  for (const auto& s : spans) {
    EXPECT_EQ(s.first, covered);
    EXPECT_GE(s.frames, kMinUtteranceFrames);
    covered += s.frames;
  }
  EXPECT_EQ(covered, labels.size());
  // A long take with no pause at all stays whole.
  EXPECT_EQ(utterance_spans(runs({{"AA", 400}})).size(), 1u);
}

TEST(Utterances, SentencesAndFitsAreCutAlike) {
  PreparedSplit split;
  SentenceData d;
  d.name = "take";
  d.labels = runs({{"AA", 150}, {"SIL", 10}, {"B", 150}});
  d.frames = d.labels.size();
  d.audio = FeatureMatrix::Zero(static_cast<Eigen::Index>(d.frames), 3);
  for (Eigen::Index k = 0; k < d.audio.rows(); ++k) d.audio(k, 0) = static_cast<double>(k);
  d.seconds = d.frames / 25.0;
  SentenceData short_one = d;
  short_one.name = "line";
  short_one.labels.resize(100);
  short_one.frames = 100;
  short_one.audio.conservativeResize(100, Eigen::NoChange);
  split.sentences = {d, short_one};
  split.media = {"take.mp4", "line.mp4"};
  split.positions = {0, 1};
  std::vector<SentenceFit> fits(2);
  for (std::size_t i = 0; i < 2; ++i) {
    const std::size_t n = split.sentences[i].frames;
    fits[i].params = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), 2);
    for (std::size_t k = 0; k < n; ++k) fits[i].params(static_cast<Eigen::Index>(k), 1) = static_cast<double>(k);
    fits[i].poses.resize(n);
    fits[i].landmarks68.assign(n, Shape::Zero(68, 2));
    fits[i].detected68.assign(n, Shape::Zero(68, 2));
    fits[i].failed.assign(n, false);
  }
  cut_into_utterances(split, &fits);
  ASSERT_EQ(split.sentences.size(), 3u);
  ASSERT_EQ(fits.size(), 3u);
  EXPECT_EQ(split.sentences[0].name, "take@000000");
  EXPECT_EQ(split.sentences[1].name, "take@000155");
  EXPECT_EQ(split.sentences[2].name, "line");  // short: one utterance, its name unchanged
  EXPECT_EQ(split.media, (std::vector<std::filesystem::path>{"take.mp4", "take.mp4", "line.mp4"}));
  EXPECT_EQ(split.positions, (std::vector<std::size_t>{0, 0, 1}));
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const auto& s = split.sentences[i];
    EXPECT_EQ(s.labels.size(), s.frames);
    EXPECT_EQ(static_cast<std::size_t>(s.audio.rows()), s.frames);
    EXPECT_EQ(static_cast<std::size_t>(fits[i].params.rows()), s.frames);
    EXPECT_EQ(fits[i].poses.size(), s.frames);
    EXPECT_EQ(fits[i].detected68.size(), s.frames);
    // The same frames of audio and fit: the first frame's index survives in both.
    EXPECT_EQ(s.audio(0, 0), fits[i].params(0, 1));
  }
  EXPECT_EQ(split.sentences[1].audio(0, 0), 155.0);
  EXPECT_EQ(split.sentences[0].first_frame, 0u);
  EXPECT_EQ(split.sentences[1].first_frame, 155u);  // its place in the take, for its fit
  EXPECT_EQ(piece_of(fits[0], {5, 3}).params(0, 1), 5.0);
  EXPECT_THROW(piece_of(fits[0], {154, 2}), std::invalid_argument);
  EXPECT_NEAR(split.sentences[0].seconds + split.sentences[1].seconds, d.seconds, 1e-12);
  fits.emplace_back();
  EXPECT_THROW(cut_into_utterances(split, &fits), std::invalid_argument);
}

// Recognised labels carry other silences: they are cut where the aligned labels of the same
// take are, and a take the aligned split lacks is left out.
TEST(Utterances, ASplitIsCutWhereAnotherOfTheSameTakesIs) {
  PreparedSplit aligned, recognised;
  SentenceData d;
  d.name = "take";
  d.labels = runs({{"AA", 150}, {"SIL", 10}, {"B", 150}});
  d.frames = d.labels.size();
  d.audio = FeatureMatrix::Zero(static_cast<Eigen::Index>(d.frames), 1);
  aligned.sentences = {d};
  aligned.media = {"take.mp4"};
  SentenceData r = d;
  r.labels = runs({{"AA", 40}, {"SIL", 20}, {"B", 250}});  // its pause elsewhere
  SentenceData other = r;
  other.name = "other";
  recognised.sentences = {r, other};
  recognised.media = {"take.mp4", "other.mp4"};
  ASSERT_EQ(utterance_spans(r.labels).size(), 2u);
  const UtteranceCuts cuts = utterance_cuts(aligned, nullptr);
  cut_into_utterances(recognised, nullptr, &cuts);
  ASSERT_EQ(recognised.sentences.size(), 2u);
  EXPECT_EQ(recognised.sentences[0].name, "take@000000");
  EXPECT_EQ(recognised.sentences[1].name, "take@000155");
  EXPECT_EQ(recognised.sentences[1].first_frame, 155u);
  EXPECT_EQ(recognised.sentences[1].labels.front().phone, "B");  // the recognised labels, cut
}

// A pause holding a jump of the face (two recordings joined) is cut at the jump, not in its
// middle; a small movement is no jump.
TEST(Utterances, APauseIsCutAtAJumpCutOfTheVideo) {
  const auto labels = runs({{"AA", 150}, {"SIL", 20}, {"B", 150}});  // the pause: frames 150-169
  std::vector<double> jumps(labels.size(), 0.005);
  EXPECT_EQ(utterance_spans(labels, jumps)[1].first, 160u);  // no jump: the middle
  jumps[153] = 0.02;                                         // under kJumpCutShare
  EXPECT_EQ(utterance_spans(labels, jumps)[1].first, 160u);
  jumps[153] = 0.2;
  EXPECT_EQ(utterance_spans(labels, jumps)[1].first, 153u);
  jumps[150] = 0.5;  // the pause's first frame: a cut there would leave no silence before it
  EXPECT_EQ(utterance_spans(labels, jumps)[1].first, 153u);

  // From a fit: the face's points moved by a tenth of its size between frames 2 and 3.
  SentenceFit fit;
  Shape face(4, 2);
  face << 0, 0, 10, 0, 0, 10, 10, 10;
  for (int k = 0; k < 5; ++k) {
    Shape p = face;
    if (k >= 3) p.col(0).array() += 0.1 * std::sqrt(50.0);  // the RMS spread is sqrt(50)
    fit.detected68.push_back(p);
    fit.failed.push_back(false);
  }
  const auto j = face_jumps(fit);
  ASSERT_EQ(j.size(), 5u);
  EXPECT_EQ(j[0], 0.0);
  EXPECT_NEAR(j[2], 0.0, 1e-12);
  EXPECT_NEAR(j[3], 0.1, 1e-12);
  fit.failed[3] = true;  // no face: no jump known
  EXPECT_EQ(face_jumps(fit)[3], 0.0);
}

// The hold-out rule: 10 % (at least 2) of 20 or more, by the hash of seed and name, so the
// same names give the same choice in any order and another seed another one.
TEST(Utterances, HeldOutUtterancesFollowTheRuleAndLeaveTheRest) {
  std::vector<std::string> names;
  for (int k = 0; k < 19; ++k) names.push_back("take@" + std::to_string(1000 + k * 80));
  EXPECT_TRUE(held_out_indices(names, 1).empty());
  names.push_back("take@999999");
  const auto held = held_out_indices(names, 1);
  ASSERT_EQ(held.size(), 2u);
  EXPECT_LT(held[0], held[1]);
  std::vector<std::string> reversed(names.rbegin(), names.rend());
  const auto again = held_out_indices(reversed, 1);
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(reversed[again[1]], names[held[0]]);
  EXPECT_EQ(reversed[again[0]], names[held[1]]);
  std::vector<std::size_t> other_seed;
  for (std::uint64_t seed = 2; seed < 6 && other_seed.empty(); ++seed)
    if (held_out_indices(names, seed) != held) other_seed = held_out_indices(names, seed);
  EXPECT_FALSE(other_seed.empty());
  for (int k = 0; k < 20; ++k) names.push_back("more@" + std::to_string(k));
  EXPECT_EQ(held_out_indices(names, 1).size(), 4u);  // 10 % of 40

  PreparedSplit split;
  std::vector<SentenceFit> fits;
  for (const auto& n : names) {
    SentenceData s;
    s.name = n;
    split.sentences.push_back(s);
    split.media.push_back(n + ".mp4");
    SentenceFit f;
    f.psnr_db = static_cast<double>(split.sentences.size());
    fits.push_back(f);
  }
  std::vector<SentenceFit> held_fits;
  const PreparedSplit out = hold_out_utterances(split, &fits, &held_fits, 1);
  ASSERT_EQ(out.sentences.size(), 4u);
  ASSERT_EQ(held_fits.size(), 4u);
  EXPECT_EQ(split.sentences.size(), names.size() - 4);
  EXPECT_EQ(fits.size(), split.sentences.size());
  const auto chosen = held_out_indices(names, 1);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(out.sentences[k].name, names[chosen[k]]);
    EXPECT_EQ(held_fits[k].psnr_db, static_cast<double>(chosen[k] + 1));  // its own fit went with it
  }
}

// Minutes of speech and what they cover: frames of SIL or without a label add time, not speech.
TEST(DataCoverage, CountsSpeechFramesPhonesAndVisemes) {
  SentenceData a, b;
  a.frames = 50;
  for (int k = 0; k < 50; ++k) a.labels.push_back({k < 10 ? "SIL" : k < 30 ? "B" : "AA", ""});
  b.frames = 25;  // no labels at all
  const DataCoverage c = data_coverage({a, b});
  EXPECT_DOUBLE_EQ(c.seconds, 3.0);
  EXPECT_DOUBLE_EQ(c.speech_seconds, 40.0 / 25);
  EXPECT_EQ(c.phones, 2u);
  EXPECT_EQ(c.phones_missing.size(), 37u);
  EXPECT_EQ(c.visemes, 2u);  // B is bilabial, AA a vowel group
  const std::string w = coverage_warning(c);
  EXPECT_NE(w.find("1.6 s of speech"), std::string::npos) << w;  // 40 frames
  EXPECT_NE(w.find("10 of the 12 visemes are never spoken"), std::string::npos) << w;
  EXPECT_EQ(data_coverage({b, a}).phones_missing, c.phones_missing);  // order does not matter
}

// An utterance holding speech its transcript does not describe is left out with its fit,
// the others of its take kept; the count training checks its minimum against agrees, and the
// take is named with the seconds that did not fit.
TEST(Utterances, AnUtteranceWithUnmatchedSpeechIsLeftOut) {
  PreparedSplit split;
  SentenceData d;
  d.name = "take";
  d.labels = runs({{"AA", 150}, {"SIL", 10}, {"B", 150}, {"SIL", 10}, {"C", 150}});  // cut at 155 and 315
  for (std::size_t k = 200; k < 225; ++k) d.labels[k].word = kUnmatchedWord;  // 1 s inside the second
  d.frames = d.labels.size();
  d.audio = FeatureMatrix::Zero(static_cast<Eigen::Index>(d.frames), 1);
  for (Eigen::Index k = 0; k < d.audio.rows(); ++k) d.audio(k, 0) = static_cast<double>(k);
  split.sentences = {d};
  split.media = {"take.mp4"};
  std::vector<SentenceFit> fits(1);
  fits[0].params = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(d.frames), 1);
  for (std::size_t k = 0; k < d.frames; ++k) fits[0].params(static_cast<Eigen::Index>(k), 0) = static_cast<double>(k);
  fits[0].poses.resize(d.frames);
  fits[0].landmarks68.assign(d.frames, Shape::Zero(68, 2));
  fits[0].failed.assign(d.frames, false);

  EXPECT_EQ(utterance_spans(d.labels).size(), 3u);
  EXPECT_FALSE(has_unmatched_speech(d.labels, {0, 155}));
  EXPECT_TRUE(has_unmatched_speech(d.labels, {155, 160}));
  EXPECT_TRUE(has_unmatched_speech(d.labels, {224, 1}));
  EXPECT_FALSE(has_unmatched_speech(d.labels, {225, 100}));
  EXPECT_EQ(utterance_count({d}), 2u);

  const FileSpeech speech = file_speech({d})[0];
  EXPECT_DOUBLE_EQ(speech.unmatched_seconds, 1.0);
  const std::string w = file_speech_warning(speech);
  EXPECT_EQ(w.rfind("take: 1.0 s of its 18.8 s do not fit its transcript", 0), 0u) << w;

  cut_into_utterances(split, &fits);
  ASSERT_EQ(split.sentences.size(), 2u);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(split.sentences[0].name, "take@000000");
  EXPECT_EQ(split.sentences[1].name, "take@000315");
  EXPECT_EQ(split.sentences[1].audio(0, 0), 315.0);
  EXPECT_EQ(fits[1].params(0, 0), 315.0);  // its own fit went with it

  // A file of one utterance with unmatched speech is left out whole.
  SentenceData line = d;
  line.name = "line";
  line.labels.resize(200);
  line.frames = 200;
  line.audio.conservativeResize(200, Eigen::NoChange);
  line.labels[100].word = kUnmatchedWord;
  PreparedSplit lines;
  lines.sentences = {line};
  lines.media = {"line.mp4"};
  cut_into_utterances(lines, nullptr);
  EXPECT_TRUE(lines.sentences.empty());
  EXPECT_EQ(utterance_count({line}), 0u);
}

// Each file's speech: a file under 5 % speech is named, one of about half speech is not.
TEST(DataCoverage, AFileWithoutSpeechIsNamed) {
  SentenceData talk, quiet;
  talk.name = "talk";
  quiet.name = "quiet";
  talk.frames = quiet.frames = 500;  // 20 s each
  for (int k = 0; k < 500; ++k) {
    talk.labels.push_back({k % 2 ? "AA" : "SIL", ""});
    quiet.labels.push_back({k < 20 ? "M" : "SIL", ""});  // 0.8 s of speech: 4 %
  }
  const auto files = file_speech({talk, quiet});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].name, "talk");
  EXPECT_DOUBLE_EQ(files[0].seconds, 20.0);
  EXPECT_DOUBLE_EQ(files[0].speech_seconds, 10.0);
  EXPECT_EQ(file_speech_warning(files[0]), "");
  EXPECT_DOUBLE_EQ(files[1].speech_seconds, 0.8);
  const std::string w = file_speech_warning(files[1]);
  EXPECT_EQ(w.rfind("quiet: 0.8 s of speech found in its 20.0 s", 0), 0u) << w;
  quiet.labels.assign(500, {"SIL", ""});
  EXPECT_NE(file_speech_warning(file_speech({quiet})[0]), "");
  for (int k = 0; k < 25; ++k) quiet.labels[k] = {"M", ""};  // 5 %: enough
  EXPECT_EQ(file_speech_warning(file_speech({quiet})[0]), "");
}
