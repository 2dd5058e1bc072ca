// The end-to-end demo: trains on the embedded corpus (tens of seconds; label `slow`).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

// The whole pipeline through the binary: train on 40 embedded sentences, evaluate on 10,
// synthesise one to video (under a minute on 2 cores).
TEST(Cli, DemoTrainsEvaluatesAndWritesVideos) {
  auto dir = temp_dir("demo");
  auto r = run_talkhead("-q demo --out " + quote((dir / "out").string()) + " --cache " + quote((dir / "cache").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("10 test sentences"), std::string::npos) << r.out;
  // The Table 1 rows: "METHOD  AMSE +- SD  ACC +- SD  NMSE  LIP". Every method of the model,
  // each with a figure a broken model would not reach: the mean face scores 0 by definition,
  // every other method correlates with the real face (this corpus: 0.30 to 0.45).
  std::map<std::string, double> acc;
  std::istringstream table(r.out);
  for (std::string line; std::getline(table, line);) {
    std::istringstream row(line);
    std::string name, pm1, pm2;
    double amse = 0, amse_sd = 0, a = 0;
    if (row >> name >> amse >> pm1 >> amse_sd >> a >> pm2 && pm1 == "+-" && pm2 == "+-") acc[name] = a;
  }
  for (const char* m : {"ssgpdm-vlmm-optimise", "ssgpdm-vlmm-predict", "mean-face", "window-regression",
                        "phone-regression", "voice-puppetry", "dnn-window", "dnn-window-audio", "dnn-window-phones",
                        "dnn-stream"})
    EXPECT_TRUE(acc.count(m)) << m << " missing from\n" << r.out;
  EXPECT_EQ(acc.size(), 10u) << r.out;
  for (const auto& [name, a] : acc) {
    if (name == "mean-face") EXPECT_EQ(a, 0.0);
    else EXPECT_GT(a, 0.2) << name;
  }
  EXPECT_GT(acc["dnn-window"], acc["ssgpdm-vlmm-optimise"]);
  // One sentence synthesised, into its own directory, with every file.
  int directories = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out")) {
    if (!e.is_directory()) continue;
    ++directories;
    SCOPED_TRACE(e.path().string());
    EXPECT_GT(std::filesystem::file_size(e.path() / "video.mp4"), 10000u);
    EXPECT_GT(std::filesystem::file_size(e.path() / "compare.mp4"), 10000u);
    EXPECT_EQ(lines(slurp(e.path() / "params.csv")), 76);  // header and 75 frames
    EXPECT_TRUE(std::filesystem::exists(e.path() / "landmarks.csv"));
  }
  EXPECT_EQ(directories, 1);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "model.thm"));
}
