#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "media/media.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

namespace {
std::string video(const std::string& name) { return quote(mini_video(name).string()); }
std::string align(const std::string& name) { return quote((mini_corpus() / "align" / (name + ".align")).string()); }
}  // namespace

TEST(CliLabel, FramesFromAlignOneLinePerVideoFrame) {
  auto r = run_talkhead("label " + video("bbaf3s") + " --align " + align("bbaf3s") + " --frames");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out), 75);
  EXPECT_EQ(r.out.substr(0, 8), "0\tSIL\tsi");
  // GRID: "bin" 0.71-0.90 s, so frame 19 [0.76, 0.80) is inside it.
  auto line19 = r.out.substr(r.out.find("\n19\t") + 1);
  line19 = line19.substr(0, line19.find('\n'));
  EXPECT_EQ(line19.substr(line19.rfind('\t') + 1), "bin");
}

TEST(CliLabel, WritesHtkLabAndReadsItBack) {
  auto dir = temp_dir("cli-label");
  auto lab = (dir / "out.lab").string();
  auto r = run_talkhead("label " + video("bbaf3s") + " --transcript 'bin blue at f three soon' -o " + quote(lab));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto back = run_talkhead("label " + video("bbaf3s") + " --lab " + quote(lab) + " --frames");
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_EQ(lines(back.out), 75);
  EXPECT_NE(back.out.find("\tB\t-"), std::string::npos);  // .lab has no words
}

TEST(CliLabel, TranscriptFromAFileLabelsAsOnTheCommandLine) {
  auto dir = temp_dir("cli-label-transcript-file");
  put(dir / "t.txt", "Bin blue, at F\nthree soon.\n");
  auto file = run_talkhead("label " + video("bbaf3s") + " --transcript-file " + quote((dir / "t.txt").string()) +
                           " --frames");
  ASSERT_EQ(file.exit_code, 0) << file.err;
  auto line = run_talkhead("label " + video("bbaf3s") + " --transcript 'bin blue at f three soon' --frames");
  ASSERT_EQ(line.exit_code, 0) << line.err;
  EXPECT_EQ(file.out, line.out);
  put(dir / "empty.txt", " \n");
  expect_input_error(run_talkhead("label " + video("bbaf3s") + " --transcript-file " +
                                  quote((dir / "empty.txt").string())),
                     "empty.txt");
  expect_input_error(run_talkhead("label " + video("bbaf3s") + " --transcript-file " +
                                  quote((dir / "missing.txt").string())),
                     "missing.txt");
  EXPECT_EQ(run_talkhead("label " + video("bbaf3s") + " --transcript bin --transcript-file " +
                         quote((dir / "t.txt").string())).exit_code,
            2);
}

TEST(CliLabel, RecognizeNeedsNoText) {
  auto r = run_talkhead("label " + video("bbaf3s") + " --recognize --frames");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out), 75);
  EXPECT_NE(r.out.find("\t-\n"), std::string::npos);
}

TEST(CliLabel, UsageAndInputErrors) {
  EXPECT_EQ(run_talkhead("label " + video("bbaf3s")).exit_code, 2);
  EXPECT_EQ(run_talkhead("label " + video("bbaf3s") + " --recognize --transcript 'bin'").exit_code, 2);
  auto dir = temp_dir("cli-label-bad");
  put(dir / "unknown.align", "0 17750 sil\n17750 22500 blorptastic\n22500 30000 sil\n");
  auto r = run_talkhead("label " + video("bbaf3s") + " --align " + quote((dir / "unknown.align").string()));
  expect_input_error(r, "unknown.align");
  EXPECT_NE(r.err.find("blorptastic"), std::string::npos);
  // Video without an audio track.
  talkhead::RgbImage img{16, 16, std::vector<std::uint8_t>(16 * 16 * 3, 128)};
  talkhead::write_mp4(dir / "mute.mp4", {img, img, img}, 25.0, nullptr);
  expect_input_error(run_talkhead("label " + quote((dir / "mute.mp4").string()) + " --recognize"), "mute.mp4");
  // Output directory missing: error, nothing written.
  auto out = dir / "no" / "such" / "x.lab";
  expect_input_error(run_talkhead("label " + video("bbaf3s") + " --align " + align("bbaf3s") + " -o " +
                                  quote(out.string())),
                     "x.lab");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A 19-byte label file claiming 11 days of labels (25 M per-frame tokens before it was
// bounded: about 1 GB) is one error line, at once and in little memory, for every reader.
TEST(CliLabels, ALabelFileClaimingDaysIsRefusedInLittleMemory) {
  const auto dir = temp_dir("cli-days");
  const auto days = dir / "days.align";
  put(days, "0 24999999999 sil\n");
  const auto real = mini_corpus() / "align" / "bbaf3s.align";
  const auto model = dir / "v.json";
  ASSERT_EQ(run_talkhead("vlmm train " + quote(real.string()) + " -o " + quote(model.string())).exit_code, 0);
  for (const std::string& args :
       {"vlmm train " + quote(days.string()) + " -o " + quote((dir / "w.json").string()),
        "vlmm segment " + quote(model.string()) + " " + quote(days.string()),
        "vlmm eval " + quote(model.string()) + " " + quote(days.string()),
        "label " + quote((mini_corpus() / "video" / "bbaf3s.mpg").string()) + " --align " + quote(days.string())}) {
    SCOPED_TRACE(args);
    const auto r = run_talkhead(args);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("days.align"), std::string::npos) << r.err;
    EXPECT_LT(r.peak_rss_kb, 200 * 1024);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "w.json"));
}

TEST(CliLabel, AFrequencyWarpMovesThePhonesAndOutOfRangeIsAUsageError) {
  const std::string words = " --transcript 'bin blue at f three soon' --frames";
  auto plain = run_talkhead("label " + video("bbaf3s") + words);
  auto one = run_talkhead("label " + video("bbaf3s") + words + " --frequency-warp 1");
  auto warped = run_talkhead("label " + video("bbaf3s") + words + " --frequency-warp 1.3");
  ASSERT_EQ(warped.exit_code, 0) << warped.err;
  EXPECT_EQ(one.out, plain.out);  // 1 is no warp
  EXPECT_NE(warped.out, plain.out);
  EXPECT_EQ(lines(warped.out), 75);
  for (const std::string bad : {"0.3", "2.5", "x"}) {
    auto r = run_talkhead("label " + video("bbaf3s") + words + " --frequency-warp " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
  }
}
