// Synthesis speed on one core. The model is trained at start-up on the embedded corpus' 40
// training sentences with the default options (about a minute), or read from
// $TALKHEAD_BENCH_MODEL when set (a file from `talkhead train`).
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "corpus/corpus.hpp"
#include "media/media.hpp"
#include "model/talking_head.hpp"
#include "pipeline/stream.hpp"

using namespace talkhead;

namespace {
const std::string kCorpus = TALKHEAD_SOURCE_DIR "/data/grid-s1-mini";

struct Fixture {
  TalkingHeadModel model;
  SentenceData sentence;
  Audio audio;  // the sentence's samples at 16 kHz
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    Corpus c = scan_corpus(kCorpus);
    if (const char* path = std::getenv("TALKHEAD_BENCH_MODEL"); path && *path) {
      x.model = TalkingHeadModel::load(path);
    } else {
      auto train = read_split(kCorpus + "/splits/train.txt", c);
      auto data = prepare(train, {}, Cache(), false).sentences;
      std::vector<std::filesystem::path> media;
      for (const auto& s : train) media.push_back(s.media);
      x.model = TalkingHeadModel::train(data, media, {}, Cache());
    }
    auto test = read_split(kCorpus + "/splits/test.txt", c);
    FrontEnd fe({}, Cache());
    x.sentence = fe.sentence(test.front());
    x.audio = decode_audio(test.front().media, 16000);
    return x;
  }();
  return f;
}

// One 3 s test sentence (75 frames) from audio features and labels to visual features.
void BM_Synthesize(benchmark::State& state) {
  const auto& f = fixture();
  const std::string method = state.range(0) == 0 ? "optimise" : "predict";  // the SSGPDM's algorithms
  for (auto _ : state) benchmark::DoNotOptimize(f.model.animate(method, f.sentence.audio, f.sentence.labels));
  state.counters["x_realtime"] =
      benchmark::Counter(f.sentence.frames / 25.0, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(state.range(0) == 0 ? "optimise" : "predict");
}
BENCHMARK(BM_Synthesize)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The same sentence by each sliding-window network (target: >= 200x real time).
void BM_WindowNetwork(benchmark::State& state) {
  const auto& f = fixture();
  const std::string method = state.range(0) == 0 ? "dnn-window" : "dnn-window-audio";
  for (auto _ : state) benchmark::DoNotOptimize(f.model.animate(method, f.sentence.audio, f.sentence.labels));
  state.counters["x_realtime"] =
      benchmark::Counter(f.sentence.frames / 25.0, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(method);
}
BENCHMARK(BM_WindowNetwork)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Live animation of the sentence's audio in 40 ms pieces (talkhead stream's work: MFCC as the
// samples come, dnn-stream, parameters, landmarks and cue per frame); the target is
// <= 0.3 s of CPU per second of audio, i.e. >= 3.3x real time.
void BM_Stream(benchmark::State& state) {
  const auto& f = fixture();
  for (auto _ : state) {
    StreamAnimator s(f.model);
    for (std::size_t at = 0; at < f.audio.samples.size(); at += 640)
      benchmark::DoNotOptimize(s.push(f.audio.samples.data() + at, std::min<std::size_t>(640, f.audio.samples.size() - at)));
    benchmark::DoNotOptimize(s.finish());
  }
  state.counters["x_realtime"] = benchmark::Counter(f.audio.duration(), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Stream)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
