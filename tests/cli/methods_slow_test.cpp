// Every stored method through `talkhead synth --method`, and the default choice by the stored
// validation scores. Trains a small model through the binary (about a minute).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <sys/wait.h>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "audio/voice_shift.hpp"
#include "media/media.hpp"
#include "test_paths.hpp"
#include "trained_cli_model.hpp"

using namespace talkhead::test;

namespace {

std::string video(const std::string& name) { return quote((mini_corpus() / "video" / (name + ".mpg")).string()); }

}  // namespace

TEST(CliMethods, ListsEveryMethodWithItsValidationScores) {
  const auto& t = trained();
  auto r = run_talkhead("methods --json --model " + quote(t.model.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  const std::vector<std::string> methods = j["methods"];
  EXPECT_EQ(methods, (std::vector<std::string>{"ssgpdm-vlmm-optimise", "ssgpdm-vlmm-predict", "mean-face",
                                               "window-regression", "phone-regression", "voice-puppetry",
                                               "dnn-window", "dnn-window-audio", "dnn-window-phones", "dnn-stream",
                                               "sgpdm-sparse"}));
  // Each method scored with both kinds of labels on the 3 validation sentences.
  ASSERT_EQ(j["validation"].size(), 2 * methods.size());
  double best_aligned = -2, best_recognised = -2;
  std::string arg_aligned, arg_recognised;
  for (const auto& s : j["validation"]) {
    EXPECT_EQ(s["sentences"], 3);
    double& best = s["labels"] == "aligned" ? best_aligned : best_recognised;
    std::string& arg = s["labels"] == "aligned" ? arg_aligned : arg_recognised;
    if (s["acc"].get<double>() > best) {
      best = s["acc"];
      arg = s["method"];
    }
  }
  EXPECT_EQ(j["default_aligned"], arg_aligned);
  EXPECT_EQ(j["default_recognised"], arg_recognised);
  // sgpdm-sparse on real data beats the mean face on the validation sentences (0.25 here; with
  // 20 inducing points it collapses to a constant face, ACC 0, which this catches).
  double sparse_acc = -1, sparse_amse = -1, mean_amse = -1;
  for (const auto& s : j["validation"])
    if (s["labels"] == "aligned") {
      if (s["method"] == "sgpdm-sparse") sparse_acc = s["acc"], sparse_amse = s["amse"];
      if (s["method"] == "mean-face") mean_amse = s["amse"];
    }
  EXPECT_GT(sparse_acc, 0.1);
  EXPECT_LT(sparse_amse, mean_amse);
}

TEST(CliMethods, SynthRunsEveryStoredMethodAndNamesIt) {
  const auto& t = trained();
  auto list = nlohmann::json::parse(run_talkhead("methods --json --model " + quote(t.model.string())).out);
  const auto align = quote((mini_corpus() / "align" / "bbaf3s.align").string());
  for (const std::string method : list["methods"]) {
    SCOPED_TRACE(method);
    const auto out = t.dir / ("out-" + method);
    auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " " + video("bbaf3s") + " --align " +
                          align + " --method " + method + " -o " + quote(out.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["method"], method);
    EXPECT_EQ(j["method_chosen_by"], "--method");
    EXPECT_GT(std::filesystem::file_size(out / "video.mp4"), 1000u);
    EXPECT_EQ(lines(slurp(out / "params.csv")), 76);  // header and 75 frames
  }
  // Without --method: the stored best for the kind of labels at hand.
  for (const bool recognise : {false, true}) {
    const auto out = t.dir / (recognise ? "out-default-rec" : "out-default");
    auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " " + video("bbaf3s") +
                          (recognise ? std::string(" --recognize") : " --align " + align) + " -o " +
                          quote(out.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["method"], list[recognise ? "default_recognised" : "default_aligned"]);
    EXPECT_NE(j["method_chosen_by"].get<std::string>().find(recognise ? "recognised" : "aligned"), std::string::npos);
  }
}

// Without --method, a voice unlike the speaker's (a held-out sentence of his, 7 semitones up
// and formants 3) is animated by the best method that hears no voice, when its phones are
// known; his own voice, recognised phones and a method asked for are not judged otherwise. A
// line is judged alike whole (a video) and in pieces (audio alone).
TEST(CliMethods, AVoiceUnlikeTheSpeakersIsAnimatedByAMethodThatHearsNoVoice) {
  const auto& t = trained();
  auto list = nlohmann::json::parse(run_talkhead("methods --json --model " + quote(t.model.string())).out);
  ASSERT_TRUE(list["voice_profile"].is_object()) << list.dump();
  const double foreign_above = list["voice_profile"]["foreign_above"];
  const std::string deaf = list["default_foreign_voice"];
  EXPECT_NE(deaf, list["default_aligned"].get<std::string>());  // the choice changes
  for (const auto& type : list["types"])
    if (type["name"] == deaf) {
      EXPECT_FALSE(type["reads_audio"].get<bool>()) << deaf;
    }
  const std::string name = "sbbn6n";  // not one of the model's training or validation sentences
  const auto align = quote((mini_corpus() / "align" / (name + ".align")).string());
  auto synth = [&](const std::filesystem::path& input, const std::string& rest, const std::string& tag) {
    auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " " + quote(input.string()) + " " + rest +
                          " -o " + quote((t.dir / ("voice-" + tag)).string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const talkhead::Audio audio = talkhead::decode_audio(mini_corpus() / "video" / (name + ".mpg"), 16000);
  const auto own_wav = t.dir / "own.wav", female = t.dir / "female.wav";
  std::ofstream(own_wav, std::ios::binary) << talkhead::encode_wav(audio);
  std::ofstream(female, std::ios::binary)
      << talkhead::encode_wav(talkhead::shift_voice(audio, talkhead::VoiceShift::parse("7:3")));

  const auto own = synth(mini_corpus() / "video" / (name + ".mpg"), "--align " + align, "own");  // whole
  ASSERT_TRUE(own["voice_ratio"].is_number()) << own.dump();
  EXPECT_LT(own["voice_ratio"].get<double>(), foreign_above);
  EXPECT_EQ(own["method"], list["default_aligned"]);
  const auto own_in_pieces = synth(own_wav, "--align " + align, "own-wav");
  ASSERT_TRUE(own_in_pieces["voice_ratio"].is_number()) << own_in_pieces.dump();
  EXPECT_NEAR(own_in_pieces["voice_ratio"].get<double>(), own["voice_ratio"].get<double>(), 0.02);
  EXPECT_EQ(own_in_pieces["method"], list["default_aligned"]);

  const auto higher = synth(female, "--align " + align, "female");
  ASSERT_TRUE(higher["voice_ratio"].is_number()) << higher.dump();
  EXPECT_GT(higher["voice_ratio"].get<double>(), foreign_above);
  EXPECT_EQ(higher["method"], deaf);
  EXPECT_NE(higher["method_chosen_by"].get<std::string>().find("hear no voice"), std::string::npos)
      << higher["method_chosen_by"];
  EXPECT_EQ(higher["frequency_warp"], 1.0);  // aligned as it is unless asked
  // --frequency-warp auto: the higher voice lies nearest the speaker's read lower (1.24), so its
  // phones are aligned again so; the speaker's own voice is not judged foreign and keeps them.
  const auto warped = synth(female, "--align " + align + " --frequency-warp auto", "female-warped");
  EXPECT_EQ(warped["method"], deaf);
  EXPECT_EQ(warped["frequency_warp"], 1.24) << warped.dump();
  EXPECT_NE(warped["method_chosen_by"].get<std::string>().find("frequency warp 1.24"), std::string::npos)
      << warped["method_chosen_by"];
  EXPECT_EQ(synth(own_wav, "--align " + align + " --frequency-warp auto", "own-warped")["frequency_warp"], 1.0);
  EXPECT_EQ(synth(female, "--align " + align + " --frequency-warp 1.1", "female-fixed")["frequency_warp"], 1.1);
  const auto lab = t.dir / "female.lab";  // phones read from a file are not aligned: no warp
  ASSERT_EQ(run_talkhead("-q label " + quote(female.string()) + " --align " + align + " -o " + quote(lab.string())).exit_code, 0);
  EXPECT_TRUE(synth(female, "--lab " + quote(lab.string()) + " --frequency-warp auto", "female-lab")["frequency_warp"].is_null());
  for (const std::string bad : {"high", "0.2", "nan"}) {
    auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " " + quote(female.string()) +
                          " --align " + align + " --frequency-warp " + bad + " -o " + quote((t.dir / "bad-warp").string()));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--frequency-warp"), std::string::npos) << r.err;
  }
  const auto recognised = synth(female, "--recognize", "female-rec");
  EXPECT_EQ(recognised["method"], list["default_recognised"]);
  EXPECT_TRUE(recognised["voice_ratio"].is_null());
  EXPECT_TRUE(recognised["frequency_warp"].is_null());
  const auto asked = synth(female, "--align " + align + " --method dnn-window", "female-asked");
  EXPECT_EQ(asked["method"], "dnn-window");
  EXPECT_TRUE(asked["voice_ratio"].is_null());
}

// A model of the mini corpus' training split beside the trained one (its cache shared), trained
// with `flags`.
std::filesystem::path model_trained_with(const std::string& name, const std::string& flags) {
  const auto& t = trained();
  const auto path = t.dir / name;
  auto r = run_talkhead("-q train " + quote(mini_corpus().string()) + " --split " + quote((t.dir / "train.txt").string()) +
                        " -o " + quote(path.string()) + " --cache " + quote((t.dir / "cache").string()) +
                        " --texture-scale 0.25 " + flags);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

// A model with phoneme switching (the registry's other SSGPDM rows), no networks.
const std::filesystem::path& phoneme_model() {
  static const std::filesystem::path m =
      model_trained_with("phoneme.thm", "--switching phoneme --max-frames 20 --train-iterations 10 --no-networks");
  return m;
}

// A model of the method no other option trains: dnn-conv, small (seconds).
const std::filesystem::path& conv_model() {
  static const std::filesystem::path m =
      model_trained_with("conv.thm", "--methods dnn-conv --conv-channels 8 --conv-depth 1 --conv-epochs 2");
  return m;
}

std::vector<std::string> json_methods(const std::filesystem::path& model) {
  auto r = run_talkhead("methods --json --model " + quote(model.string()));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out)["methods"];
}

// What Python's Model.methods says of a model file, through the built module.
std::vector<std::string> python_methods(const std::filesystem::path& model) {
  const auto script = model.parent_path() / (model.stem().string() + "-methods.py");
  put(script, "import json, sys\nimport talkhead\nprint(json.dumps(talkhead.Model.load(sys.argv[1]).methods))\n");
  const auto out = model.parent_path() / (model.stem().string() + "-methods.json");
  const std::string command = "PYTHONPATH=" + quote(TALKHEAD_PYTHON_DIR) + " /usr/bin/python3 " +
                              quote(script.string()) + " " + quote(model.string()) + " > " + quote(out.string());
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  return nlohmann::json::parse(slurp(out));
}

// Every row of the registry is held by one of the three models, named alike by `methods --json`,
// Python's Model.methods and `synth --method` (which also takes the rows' aliases).
TEST(CliMethods, EveryRegistryNameRoundTripsThroughMethodsPythonAndSynth) {
  const auto& t = trained();
  auto registry = run_talkhead("methods --json");
  ASSERT_EQ(registry.exit_code, 0) << registry.err;
  std::vector<std::string> names;
  for (const auto& row : nlohmann::json::parse(registry.out)) names.push_back(row["name"]);
  ASSERT_GE(names.size(), 4u);
  const std::filesystem::path models[] = {t.model, phoneme_model(), conv_model()};
  std::vector<std::string> held;
  for (const auto& m : models) {
    const auto listed = json_methods(m);
    EXPECT_EQ(python_methods(m), listed) << m;
    held.insert(held.end(), listed.begin(), listed.end());
  }
  std::sort(held.begin(), held.end());
  held.erase(std::unique(held.begin(), held.end()), held.end());  // both hold the trained linear methods
  std::sort(names.begin(), names.end());
  EXPECT_EQ(held, names);
  const auto align = quote((mini_corpus() / "align" / "bbaf3s.align").string());
  auto synth = [&](const std::filesystem::path& model, const std::string& method) {
    const auto out = t.dir / ("rt-" + model.stem().string() + "-" + method);
    auto r = run_talkhead("-q synth --model " + quote(model.string()) + " " + video("bbaf3s") + " --align " + align +
                          " --method " + method + " -o " + quote(out.string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out)["method"].get<std::string>() : std::string();
  };
  for (const auto& method : json_methods(phoneme_model())) EXPECT_EQ(synth(phoneme_model(), method), method);
  EXPECT_EQ(synth(conv_model(), "dnn-conv"), "dnn-conv");
  // The aliases resolve to the row the model holds.
  EXPECT_EQ(synth(phoneme_model(), "optimise"), "ssgpdm-phoneme-optimise");
  EXPECT_EQ(synth(t.model, "predict"), "ssgpdm-vlmm-predict");
}

TEST(CliMethods, AnUnknownOrAbsentMethodIsAUsageError) {
  const auto& t = trained();
  auto r = run_talkhead("synth --model " + quote(t.model.string()) + " " + video("bbaf3s") + " -o " +
                        quote((t.dir / "x").string()) + " --method dnn-windw");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("dnn-windw"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dnn-window-audio"), std::string::npos) << r.err;  // the list of methods
  EXPECT_EQ(lines(r.err), 1) << r.err;
  // A real method name this (vlmm) model does not hold.
  r = run_talkhead("synth --model " + quote(t.model.string()) + " " + video("bbaf3s") + " -o " +
                   quote((t.dir / "x").string()) + " --method ssgpdm-phoneme-optimise");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(t.model.string()), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(t.dir / "x"));
}

TEST(CliMethods, SynthExportsLipSyncFilesAndCuesFollowTheModel) {
  const auto& t = trained();
  const auto align = quote((mini_corpus() / "align" / "bbaf3s.align").string());
  const auto out = t.dir / "out-export";
  auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " " + video("bbaf3s") + " --align " + align +
                        " --export all -o " + quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["exports"].size(), 7u);
  EXPECT_EQ(lines(slurp(out / "mouth.csv")), 76);
  const auto cues = nlohmann::json::parse(slurp(out / "cues.json"));
  EXPECT_EQ(cues["mouthCues"].front()["start"], 0.0);
  // `cues --model` writes what synth exported (the same default method and labels).
  auto c = run_talkhead("-q cues " + video("bbaf3s") + " --align " + align + " --model " + quote(t.model.string()));
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(c.out, slurp(out / "cues.tsv"));
}

TEST(CliMethods, BatchWritesEveryLineAndReportsAFailedOne) {
  const auto& t = trained();
  const auto dir = t.dir / "batch";
  std::filesystem::create_directories(dir);
  put(dir / "list.tsv", (mini_corpus() / "video" / "bbaf3s.mpg").string() + "\tbin blue at f three soon\n" +
                            (mini_corpus() / "video" / "bbal6n.mpg").string() + "\n" +  // its .align is not beside it
                            "missing.wav\tbin blue\n");
  auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " --batch " + quote((dir / "list.tsv").string()) +
                        " -o " + quote((dir / "out").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.wav: no such file"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["lines"].size(), 3u);
  EXPECT_EQ(j["failed"], 1);
  EXPECT_EQ(j["lines"][0]["ok"], true);
  EXPECT_EQ(j["lines"][1]["labels"], "recognised");
  EXPECT_EQ(j["lines"][2]["ok"], false);
  for (const char* name : {"bbaf3s", "bbal6n"}) EXPECT_EQ(lines(slurp(dir / "out" / name / "params.csv")), 76) << name;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "missing"));
}

// A sentence's audio as raw 16-bit little-endian PCM, the form `talkhead stream` reads.
std::filesystem::path write_pcm(const std::filesystem::path& dir) {
  const talkhead::Audio a = talkhead::decode_audio(mini_corpus() / "video" / "bbaf3s.mpg", 16000);
  std::string bytes;
  for (float s : a.samples) {
    const auto v = static_cast<std::int16_t>(std::clamp(s * 32767.0f, -32768.0f, 32767.0f));
    bytes.append(reinterpret_cast<const char*>(&v), 2);
  }
  put(dir / "line.s16", bytes);
  return dir / "line.s16";
}

TEST(CliMethods, StreamGivesALinePerFrameWithinTheLookAheadAndClearErrors) {
  const auto& t = trained();
  const auto dir = t.dir / "stream";
  const auto pcm_file = write_pcm(dir);
  const auto pcm = quote(pcm_file.string());
  const std::string stream = "stream --model " + quote(t.model.string());
  auto r = run_talkhead(stream, pcm_file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  int n = 0;
  for (std::string line; std::getline(in, line); ++n) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"], n);
    EXPECT_LE(j["latency_ms"].get<double>(), 200.0);
    EXPECT_EQ(j["landmarks"].size(), 68u);  // all 68: the lower face synthesised, the rest from the background
    const std::string cue = j["cue"];
    EXPECT_TRUE(cue.size() == 1 && std::string("ABCDEFGHX").find(cue) != std::string::npos) << cue;
  }
  EXPECT_EQ(n, 75);  // 3 s: as many frames as synth gives
  // The same from the file itself (decoded), and as cue changes.
  auto file = run_talkhead(stream + " --input " + video("bbaf3s"));
  ASSERT_EQ(file.exit_code, 0) << file.err;
  EXPECT_EQ(lines(file.out), 75);
  auto cues = run_talkhead(stream + " --output cues", pcm_file);
  ASSERT_EQ(cues.exit_code, 0);
  EXPECT_EQ(cues.out.rfind("0.00\t", 0), 0u) << cues.out;
  // Bad input: a byte too many, another rate, silence, a full or closed output.
  put(dir / "odd.s16", slurp(write_pcm(dir)) + "x");
  expect_input_error(run_talkhead(stream, dir / "odd.s16"), "standard input");
  expect_input_error(run_talkhead(stream), "audio");  // nothing at all
  EXPECT_EQ(run_talkhead(stream + " --rate 44100", pcm_file).exit_code, 2);
  EXPECT_EQ(run_talkhead(stream + " --format mp3", pcm_file).exit_code, 2);
  put(dir / "silence.s16", std::string(32000, '\0'));
  auto silent = run_talkhead("-q " + stream, dir / "silence.s16");
  EXPECT_EQ(silent.exit_code, 1);
  EXPECT_NE(silent.err.find("silent"), std::string::npos) << silent.err;
  const std::string full = quote(TALKHEAD_BIN) + " " + stream + " < " + pcm + " > /dev/full 2> " +
                           quote((dir / "full").string());
  EXPECT_EQ(WEXITSTATUS(std::system(full.c_str())), 1);
  EXPECT_NE(slurp(dir / "full").find("standard output"), std::string::npos) << slurp(dir / "full");
  // A reader that goes away: an error and exit 1, not a hang or a signal.
  const std::string cmd = "{ " + quote(TALKHEAD_BIN) + " " + stream + " < " + pcm + " 2> " +
                          quote((dir / "err").string()) + "; echo $? > " + quote((dir / "code").string()) +
                          "; } | head -c 10 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(dir / "code"), "1\n");
  EXPECT_NE(slurp(dir / "err").find("standard output"), std::string::npos) << slurp(dir / "err");
}

namespace {

// A 16-bit mono WAV of at least `seconds` of speech: the embedded sentences one after another
// (again from the first when they run out); returns the transcript and the duration.
std::pair<std::string, double> long_speech(const std::filesystem::path& wav, double seconds) {
  talkhead::Audio speech;
  speech.sample_rate = 16000;
  std::string transcript;
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(mini_corpus() / "video")) names.push_back(e.path().stem());
  std::sort(names.begin(), names.end());
  for (std::size_t k = 0; speech.duration() < seconds; ++k) {
    const std::string& name = names[k % names.size()];
    const talkhead::Audio a = talkhead::decode_audio(mini_corpus() / "video" / (name + ".mpg"), 16000);
    speech.samples.insert(speech.samples.end(), a.samples.begin(), a.samples.end());
    std::ifstream align(mini_corpus() / "align" / (name + ".align"));
    for (std::string b, e, w; align >> b >> e >> w;)
      if (w != "sil" && w != "sp") transcript += (transcript.empty() ? "" : " ") + w;
  }
  put(wav, talkhead::encode_wav(speech));
  return {transcript, speech.duration()};
}

}  // namespace

// a long line is labelled from its audio read a piece at a time, then
// synthesised, drawn and encoded a piece at a time, so memory does not grow with its duration
// (every frame kept would add ~0.3 MB per frame, 7.5 MB per second here; the whole line's
// features and parameters, as before pieces, 0.1 MB per second).
TEST(CliMethods, LongSpeechIsAnimatedInBoundedMemory) {
  const auto& t = trained();
  long peak[2] = {0, 0};
  const double seconds[2] = {30, 150};
  for (int i = 0; i < 2; ++i) {
    const auto wav = t.dir / ("long" + std::to_string(i) + ".wav");
    const auto [transcript, duration] = long_speech(wav, seconds[i]);
    const auto out = t.dir / ("long-out" + std::to_string(i));
    auto r = run_talkhead("-q synth --model " + quote(t.model.string()) + " " + quote(wav.string()) +
                          " --method dnn-window --transcript " + quote(transcript) + " -o " + quote(out.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["frames"].get<double>(), duration * 25, 2.0);
    EXPECT_GT(std::filesystem::file_size(out / "video.mp4"), 10000u);
    peak[i] = r.peak_rss_kb;
    std::cerr << duration << " s of speech: peak " << r.peak_rss_kb / 1024 << " MiB\n";
  }
  // 120 s more speech: 3000 more frames, 900 MB if they were kept, 12 MB if the line's
  // features and parameters were. What is kept for the whole line: its cepstra while it is
  // labelled (5 KB a second, 0.6 MB here) and a few bytes a frame.
  EXPECT_LT(peak[1] - peak[0], 6 * 1024) << peak[0] << " KB for 30 s, " << peak[1] << " KB for 150 s";
  EXPECT_LT(peak[1], 400 * 1024) << peak[1] << " KB";
}
