// talkhead cues through the binary: every format on a real sentence, and bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

namespace {
std::string video() { return quote((mini_corpus() / "video" / "bbaf3s.mpg").string()); }
std::string align() { return quote((mini_corpus() / "align" / "bbaf3s.align").string()); }
}  // namespace

TEST(CliCues, EveryFormatCoversTheAudioWithShapeLetters) {
  auto tsv = run_talkhead("cues " + video() + " --align " + align());
  ASSERT_EQ(tsv.exit_code, 0) << tsv.err;
  std::istringstream lines(tsv.out);
  std::string line, last;
  double previous = -1;
  int n = 0;
  while (std::getline(lines, line)) {
    ASSERT_TRUE(std::regex_match(line, std::regex(R"(\d+\.\d\d\t[A-HX])"))) << line;
    const double t = std::stod(line);
    EXPECT_GT(t, previous);
    previous = t;
    last = line;
    ++n;
  }
  EXPECT_GT(n, 5);
  EXPECT_EQ(last.substr(last.size() - 2), "\tX");  // the end of the audio, idle
  EXPECT_NEAR(std::stod(last), 3.0, 0.05);       // 3 s of audio

  auto json = run_talkhead("cues " + video() + " --align " + align() + " --format json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  double t = 0;
  for (const auto& c : j["mouthCues"]) {
    EXPECT_NEAR(c["start"].get<double>(), t, 1e-9);
    t = c["end"];
    EXPECT_TRUE(std::string("ABCDEFGHX").find(c["value"].get<std::string>()) != std::string::npos);
  }
  EXPECT_NEAR(t, j["metadata"]["duration"].get<double>(), 1e-9);

  auto xml = run_talkhead("cues " + video() + " --align " + align() + " --format xml");
  ASSERT_EQ(xml.exit_code, 0);
  EXPECT_EQ(xml.out.rfind("<?xml", 0), 0u);
  EXPECT_NE(xml.out.find("</rhubarbResult>"), std::string::npos);
  auto dat = run_talkhead("cues " + video() + " --align " + align() + " --format dat --dat-fps 30");
  ASSERT_EQ(dat.exit_code, 0);
  EXPECT_EQ(dat.out.rfind("MohoSwitch1\n1 X\n", 0), 0u) << dat.out;
  auto ovr = run_talkhead("cues " + video() + " --align " + align() + " --format ovr");
  ASSERT_EQ(ovr.exit_code, 0) << ovr.err;
  const auto v = nlohmann::json::parse(ovr.out);
  ASSERT_EQ(v["visemes"].size(), v["vtimes"].size());
  ASSERT_EQ(v["visemes"].size(), v["vdurations"].size());
  long ms = 0;
  for (std::size_t k = 0; k < v["vtimes"].size(); ++k) {
    EXPECT_EQ(v["vtimes"][k].get<long>(), ms);
    ms += v["vdurations"][k].get<long>();
  }
  EXPECT_NEAR(ms, 3000, 50);
  // Without extended shapes none of G, H, X appears.
  auto basic = run_talkhead("cues " + video() + " --align " + align() + " --extended-shapes ''");
  ASSERT_EQ(basic.exit_code, 0);
  // Each line "TIME<TAB>SHAPE": count the extended shapes and check every shape is one letter.
  auto shapes = [](const std::string& tsv, int& extended) {
    std::istringstream in(tsv);
    int lines = 0;
    extended = 0;
    for (std::string l; std::getline(in, l); ++lines) {
      const auto tab = l.find('\t');
      EXPECT_NE(tab, std::string::npos) << l;
      const std::string shape = tab == std::string::npos ? "" : l.substr(tab + 1);
      EXPECT_TRUE(shape.size() == 1 && std::string("ABCDEFGHX").find(shape) != std::string::npos) << l;
      extended += shape == "G" || shape == "H" || shape == "X";
    }
    return lines;
  };
  int extended = -1;
  EXPECT_GT(shapes(basic.out, extended), 3);
  EXPECT_EQ(extended, 0);
  // With them (the default), the sentence's silences are X: the option is what removed them.
  auto full = run_talkhead("cues " + video() + " --align " + align());
  ASSERT_EQ(full.exit_code, 0);
  EXPECT_GT(shapes(full.out, extended), 3);
  EXPECT_GT(extended, 0);
}

TEST(CliCues, BadInputIsOneLineAndNoFile) {
  auto dir = temp_dir("cli-cues");
  EXPECT_EQ(run_talkhead("cues " + video() + " --align " + align() + " --format yaml").exit_code, 2);
  EXPECT_EQ(run_talkhead("cues " + video() + " --align " + align() + " --extended-shapes Q").exit_code, 2);
  put(dir / "silence.lab", "0 30000000 sil\n");
  const auto out = dir / "c.tsv";
  auto r = run_talkhead("cues " + video() + " --lab " + quote((dir / "silence.lab").string()) + " -o " +
                        quote(out.string()));
  expect_input_error(r, "bbaf3s.mpg");
  EXPECT_FALSE(std::filesystem::exists(out));
  r = run_talkhead("cues " + video() + " --align " + align() + " -o " + quote((dir / "no" / "c.tsv").string()));
  expect_input_error(r, "c.tsv");
  r = run_talkhead("cues " + quote((dir / "missing.wav").string()) + " --align " + align());
  expect_input_error(r, "missing.wav");
  r = run_talkhead("cues " + video() + " --align " + align() + " --model " + quote((dir / "none.thm").string()));
  expect_input_error(r, "none.thm");
  // synth's exports are checked before the model is read.
  const std::string synth = "synth --model " + quote((dir / "none.thm").string()) + " " + video() + " -o " +
                            quote((dir / "s").string());
  EXPECT_EQ(run_talkhead(synth + " --export tsv,yaml").exit_code, 2);
  EXPECT_EQ(run_talkhead(synth + " --export tsv --dat-fps 0").exit_code, 2);
  EXPECT_EQ(run_talkhead(synth + " --export tsv --extended-shapes Q").exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "s"));
}
