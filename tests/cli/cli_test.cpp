#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;


TEST(Cli, HelpAndVersion) {
  auto r = run_talkhead("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("corpus"), std::string::npos);
  EXPECT_EQ(run_talkhead("corpus info --help").exit_code, 0);
  EXPECT_EQ(run_talkhead("mfcc --help").exit_code, 0);
  auto v = run_talkhead("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("talkhead"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_talkhead("").exit_code, 2);
  EXPECT_EQ(run_talkhead("no-such-command").exit_code, 2);
  EXPECT_EQ(run_talkhead("corpus info").exit_code, 2);
  EXPECT_EQ(run_talkhead("mfcc x.mpg --ceps abc").exit_code, 2);
}

TEST(Cli, TrainVoicesArePrintedAndBadOnesAreUsageErrors) {
  auto ok = run_talkhead("train " + quote(mini_corpus()) + " --print-options --dnn-voices=7:3,-3:-2");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out)["voice_shifts"], nlohmann::json({"7:3", "-3:-2"}));
  for (const char* bad : {"7", "20:0", "x:y"}) {  // 20: beyond the 16-semitone limit
    auto r = run_talkhead("train " + quote(mini_corpus()) + " --print-options --dnn-voices=" + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--dnn-voices"), std::string::npos) << r.err;
  }
}

TEST(Cli, TrainNetworkCoefficientsArePrintedAndOutOfRangeOnesAreUsageErrors) {
  auto ok = run_talkhead("train " + quote(mini_corpus()) + " --print-options");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out)["network_coefficients"], 13);  // the default
  for (const char* bad : {"21", "-1"}) {  // the MFCC has 20
    auto r = run_talkhead("train " + quote(mini_corpus()) + " --dnn-coefficients " + bad + " -o x.thm");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("MFCC coefficients must be 0 (all) or 1..20"), std::string::npos) << r.err;
  }
}

TEST(Cli, ThePhonesNetworkIsSkippedByItsFlagAndNotBesideMethods) {
  auto on = run_talkhead("train " + quote(mini_corpus()) + " --print-options");
  ASSERT_EQ(on.exit_code, 0) << on.err;
  EXPECT_EQ(nlohmann::json::parse(on.out)["phones_network"], true);
  auto off = run_talkhead("train " + quote(mini_corpus()) + " --print-options --no-phones-network");
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_EQ(nlohmann::json::parse(off.out)["phones_network"], false);
  auto r = run_talkhead("train " + quote(mini_corpus()) + " --methods dnn-window --no-phones-network -o x.thm");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--no-phones-network"), std::string::npos) << r.err;
}

TEST(Cli, CorpusInfoOnEmbeddedCorpus) {
  auto r = run_talkhead("corpus info " + quote(mini_corpus()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sentences"], 50);
  EXPECT_EQ(j["fps"], 25.0);
  EXPECT_EQ(j["frames"], 50 * 75 - 1);  // lrae3s has 74 frames
  EXPECT_EQ(j["labels"]["align"], 50);
  EXPECT_TRUE(j["unusable"].empty());
  auto split = run_talkhead("corpus info " + quote(mini_corpus()) + " --split " +
                            quote(mini_corpus() / "splits/test.txt") + " --json");
  EXPECT_EQ(nlohmann::json::parse(split.out)["sentences"], 10);
}

// --speech labels the sentences: GRID's 3 s sentences are one utterance each, about half
// of their time is speech, and 50 of them are too little to train on.
TEST(Cli, CorpusInfoSpeechCountsUtterancesAndSpeech) {
  const auto cache = temp_dir("cli-speech") / "cache";
  auto r = run_talkhead("corpus info " + quote(mini_corpus()) + " --speech --json --cache " + quote(cache));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& speech = j["speech"];
  EXPECT_EQ(speech["utterances"], 50);
  ASSERT_EQ(speech["files"].size(), 50u);
  for (const auto& f : speech["files"]) {
    ASSERT_EQ(f["utterances"].size(), 1u) << f.dump();
    EXPECT_EQ(f["utterances"][0]["first"], 0);
    EXPECT_EQ(f["utterances"][0]["frames"], f["frames"]);
    EXPECT_GT(f["speech_seconds"].get<double>(), 0.0);
    EXPECT_EQ(f["warning"], "");
  }
  const auto& c = speech["coverage"];
  EXPECT_NEAR(c["minutes"].get<double>(), (50 * 75 - 1) / 25.0 / 60, 1e-9);
  EXPECT_GT(c["speech_minutes"].get<double>(), 0.3 * c["minutes"].get<double>());
  EXPECT_LT(c["speech_minutes"].get<double>(), 0.8 * c["minutes"].get<double>());
  EXPECT_EQ(c["visemes"], 12);
  EXPECT_NE(c["warning"].get<std::string>().find("minutes of speech"), std::string::npos) << c.dump();
  // Text: one line each, the warning on stderr.
  r = run_talkhead("corpus info " + quote(mini_corpus()) + " --speech --cache " + quote(cache));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("utterances 50\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("of 39 phones, 12 of 12 visemes"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("corpus: warning: "), std::string::npos) << r.err;
}

TEST(Cli, CorpusInfoOnSharedCorpus) {
  if (!std::filesystem::exists(shared_corpus() / "video")) GTEST_SKIP() << "no ../shared corpus";
  auto r = run_talkhead("corpus info " + quote(shared_corpus()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["sentences"], 300);
}

TEST(Cli, CorpusInfoReportsBadItemsAndExitsOneUnlessSkipBad) {
  auto dir = temp_dir("cli") / "my corpus ü";  // spaces and non-ASCII in the path
  std::filesystem::create_directories(dir / "video");
  std::filesystem::copy(mini_video("bbaf3s"), dir / "video/good.mpg");
  put(dir / "align/good.align", "0 74500 sil\n");
  put(dir / "video/broken.mpg", "not a video");
  std::filesystem::copy(mini_video("bbaf3s"), dir / "video/late.mpg");
  put(dir / "align/late.align", "0 74500 sil\n74500 90000 bin\n");  // past the media's end
  put(dir / "align/orphan.align", "0 1000 sil\n");
  auto r = run_talkhead("corpus info " + quote(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.err), 3) << r.err;
  EXPECT_NE(r.err.find("broken.mpg"), std::string::npos);
  EXPECT_NE(r.err.find("late.align"), std::string::npos);
  EXPECT_NE(r.err.find("past the end"), std::string::npos);
  EXPECT_NE(r.err.find("orphan.align"), std::string::npos);
  EXPECT_EQ(run_talkhead("corpus info --skip-bad " + quote(dir)).exit_code, 0);
}

// File names are bytes on Linux: a name that is not UTF-8 must be read, written and named
// in errors like any other.
TEST(Cli, NonUtf8FileNamesAreReadWrittenAndNamed) {
  auto dir = temp_dir("cli") / "dir \xff\xfe";
  std::filesystem::create_directories(dir / "video");
  std::filesystem::copy(mini_video("bbaf3s"), dir / "video/b\xe9.mpg");
  auto info = run_talkhead("corpus info " + quote(dir) + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("\"sentences\": 1"), std::string::npos) << info.out;
  auto mfcc = run_talkhead("mfcc " + quote(dir / "video/b\xe9.mpg") + " -o " + quote(dir / "\xe9.csv"));
  ASSERT_EQ(mfcc.exit_code, 0) << mfcc.err;
  EXPECT_EQ(lines(slurp(dir / "\xe9.csv")), 76);  // header + 75 frames
  expect_input_error(run_talkhead("mfcc " + quote(dir / "\xff.mpg")), "\xff.mpg");
}

TEST(Cli, CorpusInfoBadDirectoryAndSplit) {
  auto dir = temp_dir("cli");
  expect_input_error(run_talkhead("corpus info " + quote(dir / "missing")), (dir / "missing").string());
  put(dir / "split.txt", "bbaf3s\nno_such_sentence\n");
  expect_input_error(run_talkhead("corpus info " + quote(mini_corpus()) + " --split " + quote(dir / "split.txt")),
                     (dir / "split.txt").string());
}

TEST(Cli, MfccWritesCsvAndLeavesNothingOnError) {
  auto dir = temp_dir("cli");
  auto r = run_talkhead("mfcc " + quote(mini_video("bbaf3s")) + " -o " + quote(dir / "f.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "f.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 19);
  int rows = 0;
  for (std::string l; std::getline(in, l);) ++rows;
  EXPECT_EQ(rows, 75);

  put(dir / "empty.mpg", "");
  expect_input_error(run_talkhead("mfcc " + quote(dir / "empty.mpg") + " -o " + quote(dir / "g.csv")),
                     (dir / "empty.mpg").string());
  EXPECT_FALSE(std::filesystem::exists(dir / "g.csv"));
  // output into a directory that does not exist
  auto r2 = run_talkhead("mfcc " + quote(mini_video("bbaf3s")) + " -o " + quote(dir / "nodir/f.csv"));
  EXPECT_EQ(r2.exit_code, 1);
  EXPECT_EQ(lines(r2.err), 1);
  // files left in dir: only what we put there and f.csv
  for (auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

