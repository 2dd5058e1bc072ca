// Throughput of the audio front end and the VLMM on the embedded GRID corpus.
#include <benchmark/benchmark.h>

#include "audio/mfcc.hpp"
#include "audio/voice_shift.hpp"
#include "phonetics/labeler.hpp"
#include "corpus/corpus.hpp"
#include "corpus/label_files.hpp"
#include "media/media.hpp"
#include "vlmm/vlmm.hpp"

using namespace talkhead;

namespace {
const std::string kCorpus = std::string(TALKHEAD_SOURCE_DIR) + "/data/grid-s1-mini";

// MFCC of one 3 s GRID sentence (decoded audio in memory): real-time factor = 3 s / time.
void BM_Mfcc(benchmark::State& state) {
  Audio audio = decode_audio(kCorpus + "/video/bbaf3s.mpg");
  Mfcc mfcc;
  for (auto _ : state) benchmark::DoNotOptimize(mfcc.compute(audio, 75, "bench"));
  state.counters["x_realtime"] = benchmark::Counter(3.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Mfcc)->Unit(benchmark::kMicrosecond);

void BM_DecodeAudio(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(decode_audio(kCorpus + "/video/bbaf3s.mpg"));
  state.counters["x_realtime"] = benchmark::Counter(3.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_DecodeAudio)->Unit(benchmark::kMillisecond);

// One 3 s GRID sentence in another voice (pitch +7, formants +3 semitones), what
// `train --dnn-voices` adds per sentence: real-time factor = 3 s / time.
void BM_ShiftVoice(benchmark::State& state) {
  Audio audio = decode_audio(kCorpus + "/video/bbaf3s.mpg");
  const VoiceShift shift = VoiceShift::parse("7:3");
  for (auto _ : state) benchmark::DoNotOptimize(shift_voice(audio, shift));
  state.counters["x_realtime"] = benchmark::Counter(3.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ShiftVoice)->Unit(benchmark::kMillisecond);

// VLMM training on 300 GRID-sized sentences (~22,500 tokens): the 50 embedded sentences'
// per-frame labels repeated six times (so the count statistics match the full corpus' size).
void BM_VlmmTrain(benchmark::State& state) {
  Corpus c = scan_corpus(kCorpus);
  std::vector<TokenSequence> seqs;
  for (int rep = 0; rep < 6; ++rep)
    for (const auto& s : c.sentences) seqs.push_back(frame_tokens(read_label_file(*s.align)));
  std::size_t tokens = 0;
  for (auto& s : seqs) tokens += s.size();
  for (auto _ : state) benchmark::DoNotOptimize(Vlmm::train(seqs, VlmmOptions{}));
  state.counters["tokens"] = static_cast<double>(tokens);
}
BENCHMARK(BM_VlmmTrain)->Unit(benchmark::kMillisecond);

// Forced alignment of one 3 s GRID sentence from its word timings, on one core: cepstra of the
// whole utterance and one grammar decoding per word (the acoustic model is loaded once).
void BM_ForcedAlign(benchmark::State& state) {
  Labeler labeler;
  Audio audio = decode_audio(kCorpus + "/video/bbaf3s.mpg", 16000);
  auto source = LabelSource::from_file(kCorpus + "/align/bbaf3s.align");
  for (auto _ : state) benchmark::DoNotOptimize(labeler.label(audio, source, "bbaf3s"));
  state.counters["x_realtime"] = benchmark::Counter(audio.duration(), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ForcedAlign)->Unit(benchmark::kMillisecond);

// Phone recognition (allphone search) of the same sentence; arg 1 = context-independent phones.
void BM_PhoneRecognition(benchmark::State& state) {
  RecognizerOptions o;
  o.context_independent = state.range(0) == 1;
  PhoneRecognizer recognizer(o);
  Audio audio = decode_audio(kCorpus + "/video/bbaf3s.mpg", 16000);
  for (auto _ : state) benchmark::DoNotOptimize(recognizer.recognize(audio, "bbaf3s"));
  state.counters["x_realtime"] = benchmark::Counter(audio.duration(), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PhoneRecognition)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
