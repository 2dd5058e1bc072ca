// Training from long takes with a transcript, as a user's recordings come: embedded corpus
// sentences joined by bench/make_takes into one take, its sound 0.8 s shorter than its
// picture, trained on alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_paths.hpp"

using namespace talkhead::test;

namespace {

RunResult make_takes(const std::string& args) {
  return run_program(std::filesystem::path(TALKHEAD_BIN).parent_path() / "make_takes", args);
}

// The first 8 training sentences of the embedded corpus joined into one take under dir/takes
// (`extra`: more make_takes options); the make_takes run.
RunResult eight_sentence_take(const std::filesystem::path& dir, const std::string& extra = "") {
  std::ifstream in(mini_corpus() / "splits/train.txt");
  std::string name, eight;
  for (int k = 0; k < 8 && in >> name; ++k) eight += name + "\n";
  put(dir / "eight.txt", eight);
  return make_takes(quote(mini_corpus().string()) + " " + quote((dir / "eight.txt").string()) + " " +
                    quote((dir / "takes").string()) + " --seconds 100" + extra);
}

}  // namespace

TEST(CliTakes, OneTakeWithItsTranscriptAndShortSoundTrains) {
  const auto dir = temp_dir("cli-takes");
  const auto takes = dir / "takes";
  auto r = eight_sentence_take(dir, " --audio-shorter 0.8");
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

  // corpus info --speech shows the same cuts, consecutive over the take.
  r = run_talkhead("corpus info " + quote(takes.string()) + " --speech --json --cache " +
                   quote((dir / "cache").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out)["speech"];
  EXPECT_EQ(info["utterances"], j["utterances"]) << info.dump();
  ASSERT_EQ(info["files"].size(), 1u);
  std::size_t next = 0;
  for (const auto& u : info["files"][0]["utterances"]) {
    EXPECT_EQ(u["first"].get<std::size_t>(), next);
    next += u["frames"].get<std::size_t>();
  }
  EXPECT_EQ(next, info["files"][0]["frames"].get<std::size_t>());
  EXPECT_NEAR(info["coverage"]["speech_minutes"].get<double>(), j["coverage"]["speech_minutes"].get<double>(), 1e-9);
  // The take's own speech: all of it, and no warning for it.
  ASSERT_EQ(j["files"].size(), 1u);
  EXPECT_EQ(j["files"][0]["name"], "take_000");
  EXPECT_NEAR(j["files"][0]["speech_seconds"].get<double>(), j["coverage"]["speech_minutes"].get<double>() * 60, 1e-9);
  EXPECT_EQ(j["files"][0]["warning"], "");
}

// Media files on the command line, each with its transcript file: footage of another camera
// (720 lines, 30 frames a second) trains, and the report says how much speech it holds.
TEST(CliTakes, MediaFilesWithTranscriptFilesTrainAndReportTheirSpeech) {
  const auto dir = temp_dir("cli-takes-hd");
  std::ifstream in(mini_corpus() / "splits/train.txt");
  std::string name, three, more;
  for (int k = 0; k < 6 && in >> name; ++k) (k < 3 ? three : more) += name + "\n";
  put(dir / "a.txt", three);
  put(dir / "b.txt", more);
  for (const char* part : {"a", "b"}) {
    auto r = make_takes(quote(mini_corpus().string()) + " " + quote((dir / (std::string(part) + ".txt")).string()) +
                        " " + quote((dir / part).string()) + " --seconds 100 --size 1280x720 --fps 30");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The words elsewhere: only --transcript-file gives them.
    std::filesystem::rename(dir / part / "txt/take_000.txt", dir / (std::string(part) + "-words.txt"));
    std::filesystem::rename(dir / part / "video/take_000.mp4", dir / (std::string(part) + ".mp4"));
  }
  const std::string files = quote((dir / "a.mp4").string()) + " " + quote((dir / "b.mp4").string());
  const std::string words = " --transcript-file " + quote((dir / "a-words.txt").string()) + " --transcript-file " +
                            quote((dir / "b-words.txt").string());
  auto r = run_talkhead("-q train " + files + words + " --cache " + quote((dir / "cache").string()) +
                        " --max-frames 20 --texture-scale 0.25 --methods phone-regression --json -o " +
                        quote((dir / "m.thm").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sentences"], 2);
  EXPECT_NEAR(j["frames"].get<double>(), 6 * 75, 6.0);  // resampled to 25 Hz
  const auto& c = j["coverage"];
  EXPECT_NEAR(c["minutes"].get<double>(), j["frames"].get<double>() / 25 / 60, 1e-9);
  // The speech the aligner found is the words' time of GRID's own alignments, within a frame
  // a word.
  double spoken = 0;
  std::size_t count = 0;
  for (const char* part : {"a", "b"}) {
    std::ifstream align(dir / part / "reference/take_000.align");
    double start, end;
    std::string word;
    while (align >> start >> end >> word)
      if (word != "sil" && word != "sp") spoken += (end - start) / 25000, ++count;
  }
  ASSERT_GT(count, 10u);
  EXPECT_NEAR(c["speech_minutes"].get<double>() * 60, spoken, 0.04 * count);
  EXPECT_EQ(c["phones_missing"].size() + c["phones"].get<std::size_t>(), 39u);
  EXPECT_NE(c["warning"].get<std::string>().find("s of speech"), std::string::npos) << c.dump();
  EXPECT_NE(r.err.find("train: warning: "), std::string::npos) << r.err;

  // Usage: a split belongs to a corpus; transcripts are one per file; a file must be media.
  r = run_talkhead("-q train " + files + " --split " + quote((dir / "a.txt").string()) + " -o x.thm");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_talkhead("-q train " + files + " --transcript-file " + quote((dir / "a-words.txt").string()) +
                   " -o " + quote((dir / "x.thm").string()));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("1 transcripts for 2 takes"), std::string::npos) << r.err;
  r = run_talkhead("-q train " + quote((dir / "a-words.txt").string()) + " -o " + quote((dir / "x.thm").string()));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("a-words.txt: not a media file"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.thm"));
}

// One take of the 40 embedded training sentences (2 minutes) and no validation split: too
// few files to hold one out, so utterances of the take are held out, scored with aligned and
// recognised phones, and synth's default is chosen by their scores.
TEST(CliTakes, WithoutValidationUtterancesOfTheTakeAreHeldOutAndScored) {
  const auto dir = temp_dir("cli-takes-holdout");
  const auto takes = dir / "takes";
  auto r = make_takes(quote(mini_corpus().string()) + " " + quote((mini_corpus() / "splits/train.txt").string()) + " " +
                      quote(takes.string()) + " --seconds 200");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string cache = " --cache " + quote((dir / "cache").string());
  r = run_talkhead("-q train " + quote(takes.string()) + cache +
                   " --max-frames 20 --texture-scale 0.25 --methods phone-regression,window-regression --json -o " +
                   quote((dir / "m.thm").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sentences"], 1);
  const auto& held = j["held_out"];
  ASSERT_GE(held.size(), 2u) << j.dump();
  for (const auto& name : held) EXPECT_EQ(name.get<std::string>().rfind("take_000@", 0), 0u) << name;
  EXPECT_NE(r.err.find("utterances of the takes held out"), std::string::npos) << r.err;
  // Every utterance is trained on or held out, none both.
  auto info = run_talkhead("corpus info " + quote(takes.string()) + " --speech --json" + cache);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto speech = nlohmann::json::parse(info.out)["speech"];
  EXPECT_EQ(speech["utterances"].get<std::size_t>(), j["utterances"].get<std::size_t>() + held.size());
  // Scores of both methods with both label kinds, on the held-out utterances.
  std::map<std::string, double> aligned;
  int recognised = 0;
  for (const auto& v : j["validation"]) {
    EXPECT_EQ(v["sentences"].get<std::size_t>(), held.size()) << v.dump();
    EXPECT_GT(v["acc"].get<double>(), 0.0) << v.dump();
    if (v["labels"] == "aligned") aligned[v["method"]] = v["acc"];
    recognised += v["labels"] == "recognised";
  }
  ASSERT_EQ(aligned.size(), 2u) << j.dump();
  EXPECT_EQ(recognised, 2);
  const std::string best = aligned["phone-regression"] > aligned["window-regression"] ? "phone-regression"
                                                                                     : "window-regression";
  EXPECT_EQ(j["default_aligned"], best);
  // Without hold-out nothing is scored.
  r = run_talkhead("-q train " + quote(takes.string()) + cache +
                   " --max-frames 20 --texture-scale 0.25 --methods phone-regression --no-validation --json -o " +
                   quote((dir / "n.thm").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto n = nlohmann::json::parse(r.out);
  EXPECT_TRUE(n["validation"].empty()) << n.dump();
  EXPECT_TRUE(n["held_out"].empty());
}

// Other voices of the speaker on a take: its utterances, cut after the voices were made, each
// learn in one; the model is the same bytes run after run, and another than without them.
TEST(CliTakes, ATakeTrainsInOtherVoicesTheSameEveryRun) {
  const auto dir = temp_dir("cli-take-voices");
  const auto takes = dir / "takes";
  auto r = eight_sentence_take(dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto train = [&](const std::string& voices, const std::string& out) {
    return run_talkhead("-q train " + quote(takes.string()) + " --cache " + quote((dir / "cache").string()) +
                        " --texture-scale 0.25 --methods dnn-stream --stream-hidden 16 --dnn-epochs 3 " + voices +
                        " --json -o " + quote((dir / out).string()));
  };
  r = train("--dnn-voices=7:3,-3:-2", "a.thm");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(nlohmann::json::parse(r.out)["utterances"].get<int>(), 4);
  r = train("--dnn-voices=7:3,-3:-2", "b.thm");  // the voices from the cache
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = train("", "plain.thm");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "a.thm"), slurp(dir / "b.thm"));
  EXPECT_NE(slurp(dir / "a.thm"), slurp(dir / "plain.thm"));
}

// A take whose transcript is not what was said over a stretch (six words of another text in
// its seventh sentence) trains on the rest: the take is named with the seconds that do not
// fit, the utterances there are left out (fewer than the same take with its right
// transcript gives), and corpus info --speech marks them.
TEST(CliTakes, ATakeWhoseTranscriptDiffersOverAStretchTrainsOnTheRest) {
  const auto dir = temp_dir("cli-takes-unmatched");
  const auto takes = dir / "takes";
  auto r = eight_sentence_take(dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto train = [&](const std::string& cache) {
    return run_talkhead("-q train " + quote(takes.string()) + " --cache " + quote((dir / cache).string()) +
                        " --max-frames 20 --texture-scale 0.25 --methods phone-regression --json -o " +
                        quote((dir / "m.thm").string()));
  };
  r = train("cache-right");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto right = nlohmann::json::parse(r.out);
  EXPECT_EQ(right["files"][0]["unmatched_seconds"].get<double>(), 0.0) << r.err;
  EXPECT_EQ(r.err.find("do not fit"), std::string::npos) << r.err;

  std::istringstream words(slurp(takes / "txt/take_000.txt"));
  std::vector<std::string> w{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
  ASSERT_EQ(w.size(), 48u);  // 8 GRID sentences of 6 words
  const std::vector<std::string> other{"however", "the", "committee", "finally", "decided", "against"};
  std::copy(other.begin(), other.end(), w.begin() + 36);
  std::string text;
  for (const auto& x : w) text += x + " ";
  put(takes / "txt/take_000.txt", text + "\n");

  r = train("cache-wrong");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto wrong = nlohmann::json::parse(r.out);
  EXPECT_NE(r.err.find("take_000: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("do not fit its transcript"), std::string::npos) << r.err;
  EXPECT_GT(wrong["files"][0]["unmatched_seconds"].get<double>(), 1.0) << r.err;
  EXPECT_LT(wrong["utterances"].get<int>(), right["utterances"].get<int>()) << r.err;
  EXPECT_GE(wrong["utterances"].get<int>(), 2);

  r = run_talkhead("corpus info " + quote(takes.string()) + " --speech --json --cache " +
                   quote((dir / "cache-wrong").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out)["speech"];
  EXPECT_EQ(info["utterances"], wrong["utterances"]) << info.dump();
  std::size_t unmatched = 0;
  for (const auto& u : info["files"][0]["utterances"]) unmatched += u["unmatched"].get<bool>();
  EXPECT_GE(unmatched, 1u) << info.dump();
}
