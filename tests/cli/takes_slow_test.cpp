// Training from long takes with a transcript, as a user's recordings come: embedded corpus
// sentences joined by bench/make_takes into one take, its sound 0.8 s shorter than its
// picture, trained on alone.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

namespace {

RunResult make_takes(const std::string& args) {
  return run_program(std::filesystem::path(TALKHEAD_BIN).parent_path() / "make_takes", args);
}

}  // namespace

TEST(CliTakes, OneTakeWithItsTranscriptAndShortSoundTrains) {
  const auto dir = temp_dir("cli-takes");
  std::ifstream in(mini_corpus() / "splits/train.txt");
  std::string name, eight;
  for (int k = 0; k < 8 && in >> name; ++k) eight += name + "\n";
  put(dir / "eight.txt", eight);
  const auto takes = dir / "takes";
  auto r = make_takes(quote(mini_corpus().string()) + " " + quote((dir / "eight.txt").string()) + " " +
                      quote(takes.string()) + " --seconds 100 --audio-shorter 0.8");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists(takes / "video/take_000.mp4"));
  EXPECT_NE(slurp(takes / "txt/take_000.txt").find("bin blue"), std::string::npos);

  r = run_talkhead("-q train " + quote(takes.string()) + " --cache " + quote((dir / "cache").string()) +
                   " --max-frames 20 --texture-scale 0.25 --methods phone-regression --json -o " +
                   quote((dir / "m.thm").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sentences"], 1);
  // Eight sentences joined: cut at the pauses between them (each about 3 s, so a cut at
  // most every other pause under the 2 s minimum) into several utterances.
  EXPECT_GE(j["utterances"].get<int>(), 4) << j.dump();
  EXPECT_LE(j["utterances"].get<int>(), 8) << j.dump();
  // The sound ends 0.8 s early: trimmed to the overlap, with a warning naming the file.
  EXPECT_NE(r.err.find("take_000.mp4"), std::string::npos) << r.err;
  // Whole: 8 x 75 frames less the 0.8 s (20 frames) the sound lacks, give or take the frame
  // of padding AAC adds.
  EXPECT_NEAR(j["frames"].get<double>(), 8 * 75 - 20, 1.0);
}
