// The end-to-end demo: trains on the embedded corpus (tens of seconds; label `slow`).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

// The whole pipeline through the binary: train on 40 embedded sentences, evaluate on 10,
// synthesise one to video (about two minutes on 2 cores).
TEST(Cli, DemoTrainsEvaluatesAndWritesVideos) {
  auto dir = temp_dir("demo");
  auto r = run_talkhead("-q demo --out " + quote((dir / "out").string()) + " --cache " + quote((dir / "cache").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("10 test sentences"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ssgpdm-vlmm-optimise"), std::string::npos);
  EXPECT_NE(r.out.find("ssgpdm-vlmm-predict"), std::string::npos);
  bool videos = false;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out"))
    if (e.is_directory())
      videos = std::filesystem::file_size(e.path() / "video.mp4") > 10000 &&
               std::filesystem::file_size(e.path() / "compare.mp4") > 10000 &&
               std::filesystem::exists(e.path() / "params.csv") && std::filesystem::exists(e.path() / "landmarks.csv");
  EXPECT_TRUE(videos);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "model.thm"));
}
