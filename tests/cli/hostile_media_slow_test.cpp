// Crafted media through the commands that read media with a model (synth, stream --input):
// animated within the media policy, its trims in the JSON, or one line naming the file (exit 1),
// never a signal, in bounded memory and time. Trains the small CLI model (about a minute).
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "support/crafted_media.hpp"
#include "test_paths.hpp"
#include "trained_cli_model.hpp"

using namespace talkhead::test;

namespace {

struct Outcome {
  RunResult run;
  double seconds;
};

Outcome timed(const std::string& args) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r = run_talkhead(args);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(r.signaled) << args;
  EXPECT_LT(r.peak_rss_kb, 500 * 1024) << args;
  return {r, s};
}

}  // namespace

TEST(CliHostileMediaWithAModel, SynthAndStreamAnimateWithinThePolicyOrNameTheFile) {
  const auto& t = trained();
  const auto dir = temp_dir("cli-hostile-synth");
  for (const auto& [name, bytes] : defective_media()) put(dir / name, bytes);
  put(dir / "phones.lab", "0 5000000 sil\n5000000 8000000 b\n8000000 11000000 ih\n11000000 20000000 sil\n");
  const std::string model = " --model " + quote(t.model.string());
  const std::string lab = " --lab " + quote((dir / "phones.lab").string());
  auto synth = [&](const std::string& name) {
    return timed("-q synth" + model + " " + quote((dir / name).string()) + lab + " --method window-regression -o " +
                 quote((dir / ("out-" + name)).string()));
  };
  // Within the policy: animated, and the JSON says what was trimmed.
  for (const auto& [name, frames, warning] :
       {std::tuple<std::string, int, std::string>{"back.flv", 75, "2 video frames with out-of-order timestamps were dropped"},
        {"short.flv", 55, "audio (2.20 s) and video (3.00 s) differ by 0.80 s: both trimmed to their overlap of 55 frames"}}) {
    const Outcome o = synth(name);
    ASSERT_EQ(o.run.exit_code, 0) << o.run.err;
    EXPECT_LT(o.seconds, 10.0) << name << ": a hang bound, not a speed figure";
    const auto j = nlohmann::json::parse(o.run.out);
    EXPECT_EQ(j["frames"], frames) << name;
    // The crafted pictures hold no face: the mouth is drawn on the model's background.
    ASSERT_EQ(j["warnings"].size(), 2u) << j.dump();
    EXPECT_EQ(j["warnings"][0], (dir / name).string() + ": " + warning);
    EXPECT_EQ(j["warnings"][1], (dir / name).string() + ": no face found in its video: the face is drawn on the model's background");
    EXPECT_NE(o.run.err.find(warning), std::string::npos) << o.run.err;
  }
  // Beyond it: one line naming the file, nothing written.
  for (const auto& [name, problem] :
       {std::pair<std::string, std::string>{"gap.flv", "video timestamps jump by 3598.44 s"},
        {"mute.flv", "has no decodable audio stream"},
        {"day.flv", "although its header states 86400.00 s: a truncated file"}}) {
    const Outcome o = synth(name);
    expect_input_error(o.run, name);
    EXPECT_NE(o.run.err.find(problem), std::string::npos) << o.run.err;
    EXPECT_LT(o.seconds, 10.0) << name;
    EXPECT_FALSE(std::filesystem::exists(dir / ("out-" + name) / "video.mp4")) << name;
  }
  // stream --input reads the audio alone: the gap in the video is not its concern.
  const Outcome streamed = timed("stream" + model + " --input " + quote((dir / "gap.flv").string()));
  ASSERT_EQ(streamed.run.exit_code, 0) << streamed.run.err;
  EXPECT_EQ(lines(streamed.run.out), 75);
  for (const std::string name : {"mute.flv", "day.flv"}) {
    const Outcome o = timed("stream" + model + " --input " + quote((dir / name).string()));
    expect_input_error(o.run, name);
  }
}
