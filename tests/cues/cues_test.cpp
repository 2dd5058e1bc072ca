// Mouth cues: the phone table, the rules, and golden files of every format.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "cues/cue_exporter.hpp"
#include "cues/mouth_controls.hpp"

using namespace talkhead;

namespace {

PhoneAlignment phones(const std::vector<std::tuple<double, double, std::string>>& s) {
  PhoneAlignment out;
  for (const auto& [a, b, p] : s) out.push_back({a, b, p, "-"});
  return out;
}

std::string letters(const std::vector<MouthCue>& cues) {
  std::string s;
  for (const auto& c : cues) s += c.shape;
  return s;
}

}  // namespace

TEST(MouthCues, PhoneTableFollowsRhubarbsShapes) {
  for (const char* p : {"P", "B", "M"}) EXPECT_EQ(phone_shape(p), 'A') << p;
  for (const char* p : {"T", "K", "S", "IY", "N"}) EXPECT_EQ(phone_shape(p), 'B') << p;
  for (const char* p : {"EH", "AE"}) EXPECT_EQ(phone_shape(p), 'C') << p;
  EXPECT_EQ(phone_shape("AA"), 'D');
  for (const char* p : {"AO", "ER"}) EXPECT_EQ(phone_shape(p), 'E') << p;
  for (const char* p : {"UW", "OW", "W"}) EXPECT_EQ(phone_shape(p), 'F') << p;
  for (const char* p : {"F", "V"}) EXPECT_EQ(phone_shape(p), 'G') << p;
  EXPECT_EQ(phone_shape("L"), 'H');
  EXPECT_EQ(phone_shape("SIL"), 'X');
}

TEST(MouthCues, RulesGapsAndCoverage) {
  // "sil B AA T sil" then a gap to the end of the audio.
  auto c = cues_from_phones(phones({{0, 0.3, "SIL"}, {0.3, 0.4, "B"}, {0.4, 0.6, "AA"}, {0.6, 0.7, "T"}}), 1.0);
  EXPECT_EQ(letters(c), "XADBX");
  EXPECT_EQ(c.front().start, 0);
  EXPECT_EQ(c.back().end, 1.0);
  for (std::size_t k = 1; k < c.size(); ++k) EXPECT_EQ(c[k].start, c[k - 1].end);
  // HH takes the next vowel's shape; S before UW is already rounded.
  EXPECT_EQ(letters(cues_from_phones(phones({{0, 0.1, "HH"}, {0.1, 0.3, "AA"}}), 0.3)), "D");
  EXPECT_EQ(letters(cues_from_phones(phones({{0, 0.1, "S"}, {0.1, 0.3, "UW"}}), 0.3)), "F");
  // Without extended shapes: F shows B, L shows C, silence A.
  CueOptions basic;
  basic.extended_shapes = "";
  EXPECT_EQ(letters(cues_from_phones(phones({{0, 0.1, "SIL"}, {0.1, 0.2, "F"}, {0.2, 0.3, "L"}}), 0.3, basic)),
            "ABC");
  // A 20 ms T between two vowels is too short to see; a 20 ms closure is kept.
  EXPECT_EQ(letters(cues_from_phones(phones({{0, 0.2, "AA"}, {0.2, 0.22, "T"}, {0.22, 0.4, "EH"}}), 0.4)), "DC");
  EXPECT_EQ(letters(cues_from_phones(phones({{0, 0.2, "AA"}, {0.2, 0.22, "M"}, {0.22, 0.4, "EH"}}), 0.4)), "DAC");
  CueOptions bad;
  bad.extended_shapes = "GQ";
  EXPECT_THROW(cues_from_phones({}, 1.0, bad), InputError);
  EXPECT_THROW(cues_from_phones({}, 0.0), InputError);
}

TEST(CueFormats, GoldenFiles) {
  const CueTrack cues{{{0, 0.3, 'X'}, {0.3, 0.41, 'A'}, {0.41, 1.0, 'D'}}, {{0, 0.3, 0}, {0.3, 0.4104, 1}, {0.4104, 1.0, 10}}};
  const CueMetadata m{"line \"1\".wav", 1.0, 24};
  EXPECT_EQ(cue_exporter("tsv").text(cues, m), "0.00\tX\n0.30\tA\n0.41\tD\n1.00\tX\n");
  EXPECT_EQ(cue_exporter("json").text(cues, m),
            "{\n  \"metadata\": {\n    \"soundFile\": \"line \\\"1\\\".wav\",\n    \"duration\": 1.00\n  },\n"
            "  \"mouthCues\": [\n    { \"start\": 0.00, \"end\": 0.30, \"value\": \"X\" },\n"
            "    { \"start\": 0.30, \"end\": 0.41, \"value\": \"A\" },\n"
            "    { \"start\": 0.41, \"end\": 1.00, \"value\": \"D\" }\n  ]\n}\n");
  const auto j = nlohmann::json::parse(cue_exporter("json").text(cues, m));
  EXPECT_EQ(j["mouthCues"].size(), 3u);
  EXPECT_EQ(cue_exporter("xml").text(cues, m),
            "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n  <metadata>\n"
            "    <soundFile>line &quot;1&quot;.wav</soundFile>\n    <duration>1.00</duration>\n  </metadata>\n"
            "  <mouthCues>\n    <mouthCue start=\"0.00\" end=\"0.30\">X</mouthCue>\n"
            "    <mouthCue start=\"0.30\" end=\"0.41\">A</mouthCue>\n"
            "    <mouthCue start=\"0.41\" end=\"1.00\">D</mouthCue>\n  </mouthCues>\n</rhubarbResult>\n");
  // 24 fps: frames 1, 8 (0.30 s), 11 (0.41 s).
  EXPECT_EQ(cue_exporter("dat").text(cues, m), "MohoSwitch1\n1 X\n8 A\n11 D\n");
  // OVR: milliseconds, durations from the rounded times so that they add up.
  EXPECT_EQ(cue_exporter("ovr").text(cues, m),
            "{\n  \"visemes\": [\"sil\", \"PP\", \"aa\"],\n  \"vtimes\": [0, 300, 410],\n"
            "  \"vdurations\": [300, 110, 590]\n}\n");
  EXPECT_EQ(nlohmann::json::parse(cue_exporter("ovr").text(cues, m))["visemes"].size(), 3u);
  try {
    cue_exporter("yaml");
    ADD_FAILURE() << "an unknown format";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("tsv, json, xml, dat, ovr"), std::string::npos) << e.problem();
  }
}

TEST(Visemes, PhoneTableAndTimedCues) {
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("P")], "PP");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("V")], "FF");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("DH")], "TH");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("NG")], "kk");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("ZH")], "CH");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("L")], "nn");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("AE")], "aa");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("EY")], "E");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("IY")], "I");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("OW")], "O");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("W")], "U");
  EXPECT_STREQ(ovr_viseme_names()[viseme_of_phone("SIL")], "sil");
  EXPECT_EQ(viseme_of_phone("HH"), -1);
  // HH takes the next phone's viseme; S then Z join (both SS); the tail is silence.
  auto v = viseme_cues(phones({{0.1, 0.2, "HH"}, {0.2, 0.3, "AA"}, {0.3, 0.4, "S"}, {0.4, 0.5, "Z"}}), 0.8);
  std::string names;
  for (const auto& c : v) names += std::string(ovr_viseme_names()[c.viseme]) + " ";
  EXPECT_EQ(names, "sil aa SS sil ");
  EXPECT_EQ(v.front().start, 0.0);
  EXPECT_EQ(v.back().end, 0.8);
  for (std::size_t k = 1; k < v.size(); ++k) EXPECT_EQ(v[k].start, v[k - 1].end);
  // Weights: rows sum to 1; a frame inside a long viseme is all of it, one at a boundary shares.
  Eigen::MatrixXd w = viseme_weights(v, 20, 25.0);
  for (Eigen::Index k = 0; k < w.rows(); ++k) EXPECT_NEAR(w.row(k).sum(), 1.0, 1e-12);
  EXPECT_NEAR(w(0, 0), 1.0, 1e-12);
  EXPECT_GT(w(2, 0), 0.0);
  EXPECT_GT(w(2, 10), 0.0);
  EXPECT_THROW(viseme_cues({}, 0.0), InputError);
}

namespace {

// A 68-point face, upright, jaw 100 px wide, with the mouth `open` px open and `wide` px wide.
Eigen::RowVectorXd face(double open, double wide, double scale = 1.0, double dx = 0.0) {
  Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(136);
  auto put = [&](int id, double x, double y) {
    r[2 * id] = scale * x + dx;
    r[2 * id + 1] = scale * y;
  };
  put(0, -50, 0);
  put(16, 50, 0);
  put(27, 0, -20);
  put(33, 0, 20);
  put(8, 0, 80 + open);
  put(48, -wide / 2, 45);
  put(54, wide / 2, 45);
  for (int id : {50, 51, 52}) put(id, (id - 51) * 8.0, 38);
  for (int id : {61, 62, 63}) put(id, (id - 62) * 8.0, 44);
  for (int id : {65, 66, 67}) put(id, (66 - id) * 8.0, 44 + open);
  for (int id : {56, 57, 58}) put(id, (57 - id) * 8.0, 52 + open);
  return r;
}

std::vector<int> all_ids() {
  std::vector<int> ids(68);
  for (int i = 0; i < 68; ++i) ids[i] = i;
  return ids;
}

}  // namespace

TEST(MouthControls, MeasuresAreInvariantToPoseAndFollowTheMouth) {
  Eigen::MatrixXd marks(3, 136);
  marks.row(0) = face(2, 40);
  marks.row(1) = face(2, 40, 2.5, 300);  // the same face, larger and elsewhere
  marks.row(2) = face(20, 30);           // open and narrower
  Eigen::MatrixXd m = measure_mouth(marks, all_ids());
  EXPECT_LT((m.row(0) - m.row(1)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(m(0, kLipOpening), 0.02, 1e-12);
  EXPECT_NEAR(m(0, kMouthWidth), 0.40, 1e-12);
  EXPECT_GT(m(2, kLipOpening), m(0, kLipOpening));
  EXPECT_GT(m(2, kJawOpening), m(0, kJawOpening));
  EXPECT_GT(m(2, kLipRounding), m(0, kLipRounding));  // narrower
  // Normalised over a range of those frames: the open one is the top of the range.
  MouthRange r = MouthRange::of(m);
  Eigen::MatrixXd n = normalise_mouth(m, r);
  EXPECT_EQ(n(2, kLipOpening), 1.0);
  EXPECT_EQ(n(0, kLipOpening), 0.0);
  EXPECT_GE(n.minCoeff(), 0.0);
  EXPECT_LE(n.maxCoeff(), 1.0);
  Eigen::MatrixXd w = arkit_weights(m, r);
  ASSERT_EQ(w.cols(), static_cast<Eigen::Index>(arkit_names().size()));
  EXPECT_EQ(w(2, 0), 1.0);  // jawOpen
  EXPECT_EQ(w(0, 0), 0.0);
  // A missing point is named.
  std::vector<int> ids = all_ids();
  ids.pop_back();
  try {
    measure_mouth(marks.leftCols(134), ids);
    ADD_FAILURE() << "point 67 is missing";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("point 67"), std::string::npos) << e.problem();
  }
  EXPECT_THROW(MouthRange::of(m.topRows(1)), InputError);
}

TEST(MouthCues, FromTheMouthKeepPhoneRulesAndFollowTheOpening) {
  // Frames: silence, M, a vowel barely open, half open, wide open, rounded, F, silence.
  std::vector<FrameLabel> frames = {{"SIL", "sil"}, {"M", "m"},   {"AA", "a"}, {"AA", "a"},
                                    {"AA", "a"},    {"UW", "u"},  {"F", "f"},  {"SIL", "sil"}};
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(8, kMouthControls);
  const double open[] = {0.0, 0.9, 0.1, 0.5, 0.9, 0.2, 0.9, 0.0};
  for (int k = 0; k < 8; ++k) c(k, kLipOpening) = open[k];
  c(5, kLipRounding) = 0.9;
  CueOptions o;
  o.min_duration = 0;
  auto cues = cues_from_mouth(frames, c, 25.0, 8 / 25.0, o);
  EXPECT_EQ(letters(cues), "XABCDFGX");
  EXPECT_EQ(cues.front().start, 0.0);
  EXPECT_NEAR(cues.back().end, 8 / 25.0, 1e-12);
  EXPECT_THROW(cues_from_mouth(frames, c.topRows(3), 25.0, 0.32, o), InputError);
  EXPECT_EQ(shape_openness('X'), 0);
  EXPECT_LT(shape_openness('B'), shape_openness('E'));
  EXPECT_LT(shape_openness('H'), shape_openness('C'));
  EXPECT_LT(shape_openness('C'), shape_openness('D'));
}
