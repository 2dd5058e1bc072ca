// Forced-alignment and phone-recognition report over a corpus (the acceptance figures of docs/results.md).
//
//   build/bin/align_report CORPUS [--from align|transcript] [--recognize cd|ci] [--split FILE]
//
// --from transcript aligns the words of the .align file as a plain transcript (no timings),
// to show how far the alignment finds the words by itself.
//
// For every sentence with a GRID .align: aligns its words, then reports
//  - failures (sentences that could not be aligned),
//  - word IoU: frames (25 Hz) the per-frame labels give a word against the frames of its GRID
//    span, and the share of words with IoU >= 0.8,
//  - whether each word's aligned phones are one of its dictionary pronunciations, and whether
//    the 25 Hz per-frame sequence, collapsed, still equals the concatenated pronunciations,
//  - alignment speed (decoding only, audio seconds per CPU second),
//  - with --recognize: phone error rate of allphone recognition against the alignment.
// Sentences run in parallel (OpenMP); figures do not depend on the thread count.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "corpus/corpus.hpp"
#include "corpus/labels.hpp"
#include "phonetics/labeler.hpp"

using namespace talkhead;

namespace {

std::size_t edit_distance(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::vector<std::string> speech_phones(const PhoneAlignment& a) {
  std::vector<std::string> out;
  for (const auto& p : a)
    if (p.phone != "SIL") out.push_back(p.phone);
  return out;
}

struct SentenceResult {
  bool failed = false;
  std::string error;
  std::size_t words = 0, words_iou80 = 0, words_valid_pron = 0;
  double iou_sum = 0;
  bool frames_collapse_ok = false;
  double audio_s = 0, align_cpu_s = 0, recog_cpu_s = 0;
  std::size_t ref_phones = 0, phone_edits = 0;
  AlignStats stats;
};

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

SentenceResult analyse(const SentenceFiles& s, Labeler& labeler, PhoneRecognizer* recognizer, bool from_transcript) {
  SentenceResult r;
  const std::string origin = s.align->string();
  Audio audio = decode_audio(s.media, 16000);
  r.audio_s = audio.duration();
  Segments words = read_grid_align(*s.align);
  AlignStats before = labeler.align_stats();
  double t0 = cpu_seconds();
  LabelSource source = LabelSource::from_file(*s.align);
  if (from_transcript) {
    source = {LabelSource::Kind::transcript, ""};
    for (const auto& w : words)
      if (w.label != "sil" && w.label != "sp") source.value += w.label + " ";
  }
  PhoneAlignment phones = labeler.label(audio, source, s.media.string());
  r.align_cpu_s = cpu_seconds() - t0;
  r.stats.words = labeler.align_stats().words - before.words;
  r.stats.retried = labeler.align_stats().retried - before.retried;
  r.stats.uniform = labeler.align_stats().uniform - before.uniform;

  // Tag each phone with its word's occurrence index, so repeated words are told apart.
  const std::size_t frames = static_cast<std::size_t>(std::ceil(words.back().end * 25.0 - 1e-9));
  Segments spans;
  std::vector<std::string> spoken;
  for (const auto& w : words)
    if (w.label != "sil" && w.label != "sp") {
      spans.push_back({w.start, w.end, std::to_string(spoken.size())});
      spoken.push_back(w.label);
    }
  // Occurrence index of each phone's word: the n-th run of non-silence phones with one word.
  PhoneAlignment tagged = phones;
  int index = -1;
  std::string last;
  for (auto& p : tagged) {
    if (p.phone == "SIL") { last.clear(); continue; }
    if (p.word != last) ++index;
    last = p.word;
    p.word = std::to_string(index);
  }
  auto per_frame = frame_labels(tagged, frames);
  auto gold = labels_per_frame(spans, frames, 25.0, "-");
  auto dict = shared_dictionary();
  for (std::size_t w = 0; w < spoken.size(); ++w) {
    const std::string tag = std::to_string(w);
    std::size_t inter = 0, uni = 0;
    for (std::size_t k = 0; k < frames; ++k) {
      bool a = per_frame[k].word == tag, b = gold[k] == tag;
      inter += a && b;
      uni += a || b;
    }
    double iou = uni ? static_cast<double>(inter) / uni : 1.0;
    ++r.words;
    r.iou_sum += iou;
    r.words_iou80 += iou >= 0.8;
  }
  std::vector<std::string> concatenated;
  for (const auto& [word, pron] : words_and_phones(phones)) {
    auto variants = dict->pronunciations(word);
    r.words_valid_pron += std::find(variants.begin(), variants.end(), pron) != variants.end();
    for (const auto& p : pron)
      if (concatenated.empty() || concatenated.back() != p) concatenated.push_back(p);
  }
  std::vector<std::string> collapsed;
  for (const auto& f : per_frame)
    if (f.phone != "SIL" && (collapsed.empty() || collapsed.back() != f.phone)) collapsed.push_back(f.phone);
  r.frames_collapse_ok = collapsed == concatenated;

  if (recognizer) {
    double t1 = cpu_seconds();
    auto recognised = recognizer->recognize(audio, s.media.string());
    r.recog_cpu_s = cpu_seconds() - t1;
    auto ref = speech_phones(phones);
    r.ref_phones = ref.size();
    r.phone_edits = edit_distance(speech_phones(recognised), ref);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: align_report CORPUS [--recognize cd|ci] [--split FILE]\n";
    return 2;
  }
  std::string recognize, split, from = "align";
  double lw = RecognizerOptions{}.language_weight, pip = RecognizerOptions{}.insertion_penalty;
  for (int i = 2; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--recognize") recognize = argv[i + 1];
    else if (a == "--split") split = argv[i + 1];
    else if (a == "--from") from = argv[i + 1];
    else if (a == "--lw") lw = std::stod(argv[i + 1]);
    else if (a == "--pip") pip = std::stod(argv[i + 1]);
    else { std::cerr << "align_report: unknown option " << a << "\n"; return 2; }
  }
  try {
    Corpus corpus = scan_corpus(argv[1]);
    auto sentences = split.empty() ? corpus.sentences : read_split(split, corpus);
    std::vector<SentenceFiles> todo;
    for (const auto& s : sentences)
      if (s.align) todo.push_back(s);
    std::vector<SentenceResult> results(todo.size());
    auto wall0 = std::chrono::steady_clock::now();
#pragma omp parallel
    {
      Labeler labeler;
      std::unique_ptr<PhoneRecognizer> recognizer;
      if (!recognize.empty()) {
        RecognizerOptions ro;
        ro.context_independent = recognize == "ci";
        ro.language_weight = lw;
        ro.insertion_penalty = pip;
        recognizer = std::make_unique<PhoneRecognizer>(ro);
      }
#pragma omp for schedule(dynamic)
      for (std::size_t i = 0; i < todo.size(); ++i) {
        try {
          results[i] = analyse(todo[i], labeler, recognizer.get(), from == "transcript");
        } catch (const std::exception& e) {
          results[i].failed = true;
          results[i].error = e.what();
        }
      }
    }
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    SentenceResult t;
    std::size_t failed = 0, collapse_ok = 0;
    for (const auto& r : results) {
      if (r.failed) {
        ++failed;
        std::cerr << "failed: " << r.error << "\n";
        continue;
      }
      t.words += r.words;
      t.words_iou80 += r.words_iou80;
      t.words_valid_pron += r.words_valid_pron;
      t.iou_sum += r.iou_sum;
      t.audio_s += r.audio_s;
      t.align_cpu_s += r.align_cpu_s;
      t.recog_cpu_s += r.recog_cpu_s;
      t.ref_phones += r.ref_phones;
      t.phone_edits += r.phone_edits;
      t.stats.retried += r.stats.retried;
      t.stats.uniform += r.stats.uniform;
      collapse_ok += r.frames_collapse_ok;
    }
    const std::size_t ok = todo.size() - failed;
    std::printf("labels from          %s\n", from.c_str());
    std::printf("sentences            %zu (%zu failed)\n", todo.size(), failed);
    std::printf("words                %zu (retried %zu, spread uniformly %zu)\n", t.words, t.stats.retried,
                t.stats.uniform);
    std::printf("word IoU >= 0.8      %.2f%%  (mean IoU %.3f)\n", 100.0 * t.words_iou80 / t.words, t.iou_sum / t.words);
    std::printf("pronunciation valid  %.2f%% of words\n", 100.0 * t.words_valid_pron / t.words);
    std::printf("25 Hz collapse exact %.2f%% of sentences\n", 100.0 * collapse_ok / std::max<std::size_t>(ok, 1));
    std::printf("alignment speed      %.1fx real time per core (%.1f s audio, %.2f CPU s)\n",
                t.audio_s / t.align_cpu_s, t.audio_s, t.align_cpu_s);
    if (!recognize.empty())
      std::printf("recognition (%s)     PER %.2f%% (%zu edits / %zu phones), %.2fx real time per core\n",
                  recognize.c_str(), 100.0 * t.phone_edits / t.ref_phones, t.phone_edits, t.ref_phones,
                  t.audio_s / t.recog_cpu_s);
    std::printf("wall                 %.1f s on %d threads\n", wall, omp_get_max_threads());
    return failed ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "align_report: " << e.what() << "\n";
    return 1;
  }
}
