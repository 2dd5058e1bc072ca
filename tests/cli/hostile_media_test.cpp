// Crafted media through every command that reads media without a model (label, mfcc, cues,
// corpus info, prepare): each animates within the media policy or fails with one line naming
// the file (exit 1), never a signal, in bounded memory and time. The model's readers (synth,
// stream --input) are in hostile_media_slow_test.cpp.
#include <gtest/gtest.h>

#include <chrono>

#include "cli_runner.hpp"
#include "support/crafted_media.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

namespace {

struct Crafted {
  std::filesystem::path dir;
  std::string file(const std::string& name) const { return quote((dir / "video" / name).string()); }
  // The file and its phone labels, for label and cues.
  std::string labelled(const std::string& name) const {
    return file(name) + " --lab " + quote((dir / "lab" / (std::filesystem::path(name).stem().string() + ".lab")).string());
  }
};

// The crafted files, as a corpus (video/ and align/) so the corpus commands read them too.
const Crafted& crafted() {
  static const Crafted c = [] {
    Crafted x{temp_dir("cli-hostile-media")};
    for (const auto& [name, bytes] : defective_media()) put(x.dir / "video" / name, bytes);
    put(x.dir / "video" / "longwav.wav", wav_claiming(3.0, 24 * 3600.0));
    // Phone labels read as they are (a tone cannot be aligned to words), in HTK's 100 ns units.
    const std::string lab = "0 5000000 sil\n5000000 8000000 b\n8000000 11000000 ih\n11000000 14000000 n\n"
                            "14000000 20000000 sil\n";
    for (const char* n : {"gap", "back", "day", "mute", "short", "longwav"}) put(x.dir / "lab" / (std::string(n) + ".lab"), lab);
    return x;
  }();
  return c;
}

// One command: a clean result or a clean error naming `file`, within the bounds.
RunResult bounded(const std::string& args, const std::string& file) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r = run_talkhead(args);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(r.signaled) << args;
  EXPECT_LT(r.peak_rss_kb, 500 * 1024) << args;
  EXPECT_LT(seconds, 10.0) << args << ": a hang bound, not a speed figure";
  if (r.exit_code != 0) expect_input_error(r, file);
  return r;
}

// `cmd FILE`, with the file's labels for the commands that need them.
std::string command(const Crafted& c, const std::string& cmd, const std::string& file) {
  return cmd + " " + (cmd.rfind("mfcc", 0) == 0 ? c.file(file) : c.labelled(file));
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST(CliHostileMedia, AnHourLongGapInTheVideoIsAnErrorWhereFramesAreCounted) {
  const auto& c = crafted();
  EXPECT_EQ(bounded(command(c, "label", "gap.flv"), "gap.flv").exit_code, 0);  // its audio is fine
  for (const std::string cmd : {"label --frames", "mfcc", "cues"}) {
    auto r = bounded(command(c, cmd, "gap.flv"), "gap.flv");
    EXPECT_EQ(r.exit_code, 1) << cmd;
    EXPECT_NE(r.err.find("video timestamps jump by 3598.44 s"), std::string::npos) << r.err;
  }
}

TEST(CliHostileMedia, BackwardTimestampsAreDroppedWithAWarning) {
  const auto& c = crafted();
  auto r = bounded("mfcc " + c.file("back.flv"), "back.flv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out), 75);
  EXPECT_NE(r.err.find("back.flv: 2 video frames with out-of-order timestamps were dropped"), std::string::npos) << r.err;
}

TEST(CliHostileMedia, AudioShorterByLessThanTheToleranceIsTrimmed) {
  const auto& c = crafted();
  for (const std::string cmd : {"mfcc", "label --frames"}) {
    auto r = bounded(command(c, cmd, "short.flv"), "short.flv");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(lines(r.out), 55) << cmd;
    EXPECT_NE(r.err.find("short.flv: audio (2.20 s) and video (3.00 s) differ by 0.80 s: both trimmed"), std::string::npos)
        << r.err;
  }
}

TEST(CliHostileMedia, NoAudioAndAHeaderClaimingADayAreErrors) {
  const auto& c = crafted();
  for (const std::string cmd : {"label", "mfcc", "cues"}) {
    auto mute = bounded(command(c, cmd, "mute.flv"), "mute.flv");
    EXPECT_EQ(mute.exit_code, 1);
    EXPECT_NE(mute.err.find("has no decodable audio stream"), std::string::npos) << mute.err;
    auto day = bounded(command(c, cmd, "day.flv"), "day.flv");
    EXPECT_EQ(day.exit_code, 1);
    EXPECT_NE(day.err.find("although its header states 86400.00 s: a truncated file"), std::string::npos) << day.err;
    // A WAV header claiming a day: FFmpeg reads the 3 s it holds.
    EXPECT_EQ(bounded(command(c, cmd, "longwav.wav"), "longwav.wav").exit_code, 0);
  }
}

TEST(CliHostileMedia, TheMaximumDurationIsAnOption) {
  const auto& c = crafted();
  auto r = bounded("mfcc " + c.file("longwav.wav") + " --max-media-seconds 2", "longwav.wav");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is longer than the 2.00 s a medium may last"), std::string::npos) << r.err;
  EXPECT_EQ(run_talkhead("--max-media-seconds 0 mfcc " + c.file("longwav.wav")).exit_code, 2);
}

TEST(CliHostileMedia, CorpusCommandsNameTheBadSentences) {
  const auto& c = crafted();
  const std::string corpus = quote(c.dir.string());
  auto info = run_talkhead("corpus info " + corpus);
  EXPECT_FALSE(info.signaled);
  EXPECT_LT(info.peak_rss_kb, 500 * 1024);
  EXPECT_EQ(info.exit_code, 1);
  EXPECT_NE(info.out.find("sentences  6 (3 usable)"), std::string::npos) << info.out;
  for (const char* bad : {"gap.flv: video timestamps jump", "mute.flv: has no decodable audio stream",
                          "day.flv: the audio ends at 3.00 s although its header states 86400.00 s"})
    EXPECT_NE(info.err.find(bad), std::string::npos) << info.err;
  EXPECT_EQ(count(info.err, "talkhead: error: "), 3) << info.err;
  EXPECT_EQ(count(info.err, "[warning] "), 2) << info.err;  // back.flv's dropped frames, short.flv's trim
  EXPECT_EQ(run_talkhead("corpus info --skip-bad " + corpus).exit_code, 0);
  auto prepare = run_talkhead("-q prepare " + corpus + " --cache " + quote((c.dir / "cache").string()));
  EXPECT_FALSE(prepare.signaled);
  EXPECT_LT(prepare.peak_rss_kb, 500 * 1024);
  EXPECT_EQ(prepare.exit_code, 1);
  EXPECT_TRUE(prepare.err.find("day.flv: ") != std::string::npos || prepare.err.find("gap.flv: ") != std::string::npos ||
              prepare.err.find("mute.flv: ") != std::string::npos)
      << prepare.err;
  auto skipping = run_talkhead("-q prepare --skip-bad " + corpus + " --cache " + quote((c.dir / "cache2").string()));
  EXPECT_EQ(skipping.exit_code, 0) << skipping.err;
  for (const char* bad : {"gap.flv", "mute.flv", "day.flv"}) EXPECT_NE(skipping.err.find(bad), std::string::npos) << skipping.err;
  EXPECT_NE(skipping.err.find("short.flv: audio (2.20 s) and video (3.00 s) differ by 0.80 s"), std::string::npos)
      << skipping.err;
  // Training and the AAM read the corpus too: one line naming a bad sentence, nothing written.
  for (const std::string cmd : {"train", "aam build"}) {
    const auto out = c.dir / (cmd == "train" ? "m.thm" : "m.aam");
    auto r = run_talkhead("-q " + cmd + " " + corpus + " --no-cache -o " + quote(out.string()));
    EXPECT_FALSE(r.signaled) << cmd;
    EXPECT_LT(r.peak_rss_kb, 500 * 1024) << cmd;
    EXPECT_EQ(r.exit_code, 1) << cmd << ": " << r.err;
    EXPECT_EQ(count(r.err, "talkhead: error: "), 1) << r.err;
    EXPECT_TRUE(r.err.find("day.flv: ") != std::string::npos || r.err.find("gap.flv: ") != std::string::npos ||
                r.err.find("mute.flv: ") != std::string::npos)
        << cmd << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << cmd;
  }
}
