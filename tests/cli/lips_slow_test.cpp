// The lip measures against dlib's tracks of the real video: stored by training, shown by
// `methods`, reported by `eval --json`, and the same figures from bench/lip_report on a
// synthesis' output directory. Uses the small model of trained_cli_model.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_paths.hpp"
#include "trained_cli_model.hpp"

using namespace talkhead::test;

namespace {

// bench/lip_report, built beside the talkhead binary.
RunResult lip_report(const std::string& args) {
  return run_program(std::filesystem::path(TALKHEAD_BIN).parent_path() / "lip_report", args);
}

std::string first_validation_sentence(const Trained& t) {
  std::ifstream in(t.dir / "validation.txt");
  std::string name;
  in >> name;
  return name;
}

}  // namespace

TEST(CliLips, TrainingStoresThemAndMethodsShowsThem) {
  const auto& t = trained();
  auto r = run_talkhead("methods --json --model " + quote(t.model.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& s : j["validation"]) {
    SCOPED_TRACE(s.dump());
    const auto& lips = s["lips"];
    if (s["method"] == "mean-face") {  // a still mouth follows nothing
      EXPECT_EQ(lips["opening_cc"].get<double>(), 0.0);
      continue;
    }
    ASSERT_TRUE(lips["opening_cc"].is_number());
    ASSERT_TRUE(lips["lmd_px"].is_number());
    EXPECT_GT(lips["opening_cc"].get<double>(), -1.0);
    EXPECT_LE(lips["opening_cc"].get<double>(), 1.0);
    EXPECT_GT(lips["lmd_px"].get<double>(), 0.0);
  }
  r = run_talkhead("methods --model " + quote(t.model.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("open r sp"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("LMD px"), std::string::npos) << r.out;
}

TEST(CliLips, LipReportOfASynthesisEqualsEvalsFigures) {
  const auto& t = trained();
  const std::string name = first_validation_sentence(t);
  const auto dir = temp_dir("cli-lips");
  const auto video = mini_corpus() / "video" / (name + ".mpg");
  const auto align = mini_corpus() / "align" / (name + ".align");
  const std::string cache = " --cache " + quote((t.dir / "cache").string());
  auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " " + quote(video.string()) + " --align " +
                        quote(align.string()) + " --method dnn-window -o " + quote((dir / "out").string()) + cache);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  put(dir / "list.tsv", video.string() + "\tout\t" + align.string() + "\n");
  put(dir / "one.txt", name + "\n");
  r = lip_report(quote(t.model.string()) + " " + quote((dir / "list.tsv").string()) + cache);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(lines(r.out), 2) << r.out;  // the sentence's line, then the summary
  const auto summary = nlohmann::json::parse(r.out.substr(r.out.find('\n') + 1));
  ASSERT_EQ(summary["sentences"], 1);
  const auto& tool = summary["synthesis"];
  // The AAM's own fit is closer to dlib's lips than the synthesis.
  EXPECT_GT(summary["aam_fit"]["opening_cc"].get<double>(), tool["opening_cc"].get<double>());
  EXPECT_LT(summary["aam_fit"]["lmd_px"].get<double>(), tool["lmd_px"].get<double>());

  r = run_talkhead("-q eval --json --model " + quote(t.model.string()) + " " + quote(mini_corpus().string()) +
                   " --split " + quote((dir / "one.txt").string()) + " --methods dnn-window" + cache);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto e = nlohmann::json::parse(r.out);
  const auto& lips = e["methods"][0]["lips"];
  for (const char* k : {"opening_cc", "opening_cc_speech", "width_cc", "lmd_px"}) {
    SCOPED_TRACE(k);
    ASSERT_TRUE(lips[k].is_number());
    // landmarks.csv holds 9 significant digits.
    EXPECT_NEAR(tool[k].get<double>(), lips[k].get<double>(), 1e-5);
  }
}

TEST(CliLips, LipReportRefusesABadListWithOneLine) {
  const auto dir = temp_dir("cli-lips-bad");
  put(dir / "list.tsv", "only-one-field\n");
  // The list is read before the model: no model is needed to refuse it.
  const std::string model = quote((dir / "no-model.thm").string());
  auto r = lip_report(model + " " + quote((dir / "list.tsv").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("list.tsv:1"), std::string::npos) << r.err;
  r = lip_report(model);
  EXPECT_EQ(r.exit_code, 2);
  // A good list and a model that is not there: one line naming the model.
  put(dir / "good.tsv", "a.mpg\tout\n");
  r = lip_report(model + " " + quote((dir / "good.tsv").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no-model.thm"), std::string::npos) << r.err;
}
