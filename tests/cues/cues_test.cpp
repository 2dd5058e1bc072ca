// Mouth cues: the phone table, the rules, and golden files of every format.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "cues/cue_exporter.hpp"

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
  const std::vector<MouthCue> cues = {{0, 0.3, 'X'}, {0.3, 0.41, 'A'}, {0.41, 1.0, 'D'}};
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
  try {
    cue_exporter("yaml");
    ADD_FAILURE() << "an unknown format";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("tsv, json, xml, dat"), std::string::npos) << e.problem();
  }
}
