// Visual front end speed: AAM fitting of whole GRID sentences (decode + detection/tracking +
// AAM search) on all cores, and building an AAM from prototypes.
#include <benchmark/benchmark.h>

#include "core/parallel.hpp"
#include "corpus/corpus.hpp"
#include "frontend/visual.hpp"

using namespace talkhead;

namespace {
const std::string kCorpus = TALKHEAD_SOURCE_DIR "/data/grid-s1-mini";

struct Fixture {
  std::vector<SentenceFiles> train, test;
  std::vector<std::filesystem::path> train_media;
  std::vector<FrameRef> prototypes;
  AppearanceModel aam;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    Corpus c = scan_corpus(kCorpus);
    x.train = read_split(kCorpus + "/splits/train.txt", c);
    x.test = read_split(kCorpus + "/splits/test.txt", c);
    for (const auto& s : x.train) x.train_media.push_back(s.media);
    auto data = prepare(x.train, {}, Cache(), false).sentences;
    x.prototypes = select_prototypes(data, {});
    x.aam = build_appearance_model(x.train_media, x.prototypes, {});
    return x;
  }();
  return f;
}

// All 10 test sentences (750 frames at 360x288), sentences in parallel as `aam fit` runs them.
void BM_AamFitSentences(benchmark::State& state) {
  const auto& f = fixture();
  std::size_t frames = 0;
  for (auto _ : state) {
    SerialBlas serial;
    frames = 0;
#pragma omp parallel reduction(+ : frames)
    {
      LandmarkDetector detector;
#pragma omp for schedule(dynamic)
      for (std::size_t i = 0; i < f.test.size(); ++i) frames += fit_sentence(f.aam, f.test[i].media, detector).params.rows();
    }
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_AamFitSentences)->Unit(benchmark::kMillisecond)->UseRealTime();

// Model build from the prototypes of the 40 training sentences (decode, detection, PCA,
// gradient matrix).
void BM_AamBuild(benchmark::State& state) {
  const auto& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(build_appearance_model(f.train_media, f.prototypes, {}));
  state.counters["prototypes"] = static_cast<double>(f.prototypes.size());
}
BENCHMARK(BM_AamBuild)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
