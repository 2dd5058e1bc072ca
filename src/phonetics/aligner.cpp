#include "phonetics/aligner.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <cstdlib>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/text.hpp"
#include "corpus/label_files.hpp"
#include "phonetics/phones.hpp"
#include "phonetics/sphinx_decoder.hpp"

namespace talkhead {
namespace {

constexpr double kDecoderRate = 100.0;    // PocketSphinx frames per second
// Audio that ends inside its transcript: the last word that fits must end this close to it.
constexpr double kCutShortSeconds = 0.5;
constexpr double kEndTolerance = 0.04;    // labels may overrun the audio by one video frame


// The utterance's cepstra, read from `audio` a piece at a time, after the checks every
// labeller makes of what it read.
detail::Cepstra checked_cepstra(detail::SphinxDecoder& decoder, AudioReader& audio, const std::string& origin,
                                detail::AudioSummary* summary) {
  if (audio.sample_rate() != 16000) throw InputError(origin, "alignment needs 16 kHz audio");
  detail::Cepstra ceps = decoder.cepstra(audio, summary);
  if (summary->samples == 0) throw InputError(origin, "no audio samples");
  if (summary->peak < 1.0f / 32768) throw InputError(origin, "audio is silent (all samples zero)");
  if (ceps.empty()) throw InputError(origin, "audio too short for the acoustic front end");
  return ceps;
}

// "( b ih n | b iy n )": a word's variants as a JSGF alternative.
std::string jsgf_alternatives(const std::vector<Pronunciation>& variants) {
  std::string s = "(";
  for (std::size_t v = 0; v < variants.size(); ++v) {
    if (v) s += " |";
    for (const auto& p : variants[v]) {
      s += ' ';
      s += to_lower(p);
    }
  }
  return s + " )";
}

std::string jsgf(const std::string& body) { return "#JSGF V1.0;\ngrammar align;\npublic <s> = " + body + ";\n"; }

// A word spoken as one of its variants or, at the cost of `stand_in_weight` (against 1),
// replaced by the decoder's stand-in word (sphinx_decoder.hpp): speech the transcript does
// not describe. JSGF weights are plain decimals.
std::string word_or_stand_in(const std::vector<Pronunciation>& variants, double stand_in_weight) {
  return fmt::format("( /1/ {} | /{:.32f}/ {} )", jsgf_alternatives(variants), stand_in_weight, detail::kStandInWord);
}

std::vector<std::vector<Pronunciation>> lookup(const PronouncingDictionary& dict, const std::vector<std::string>& words,
                                               const std::string& origin) {
  std::vector<std::vector<Pronunciation>> out;
  for (const auto& w : words) {
    auto variants = dict.pronunciations(w);
    if (variants.empty()) throw InputError(origin, "word '" + w + "' is not in the pronouncing dictionary");
    out.push_back(std::move(variants));
  }
  return out;
}

// Decoded phone-words (silence dropped), upper-cased.
Pronunciation spoken_phones(const std::vector<detail::DecodedSegment>& segs) {
  Pronunciation p;
  for (const auto& s : segs)
    if (!is_silence_word(s.word)) p.push_back(to_upper(s.word));
  return p;
}

PhoneSegment to_phone(const detail::DecodedSegment& d, const std::string& word) {
  PhoneSegment p;
  p.start = d.first_frame / kDecoderRate;
  p.end = (d.last_frame + 1) / kDecoderRate;
  const bool sil = is_silence_word(d.word), stand_in = detail::is_stand_in_word(d.word);  // stand-in: SIL
  p.phone = sil || stand_in ? "SIL" : to_upper(d.word);
  p.word = sil ? "sil" : word;  // a stand-in's is relabelled by label_unmatched
  return p;
}

// Merges neighbouring silences and closes sub-frame gaps, so the result is contiguous.
PhoneAlignment tidy(PhoneAlignment in) {
  PhoneAlignment out;
  for (auto& p : in) {
    if (p.end <= p.start) continue;
    if (!out.empty() && p.start < out.back().end) p.start = out.back().end;
    if (p.end <= p.start) continue;
    if (!out.empty() && out.back().phone == "SIL" && p.phone == "SIL" && out.back().word == p.word) {
      out.back().end = p.end;
      continue;
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

PhoneAligner::PhoneAligner(std::shared_ptr<const PronouncingDictionary> dictionary, AlignerOptions options)
    : dictionary_(std::move(dictionary)), options_(std::move(options)) {
  if (!(options_.stand_in_weight >= 1e-30 && options_.stand_in_weight <= 1))
    throw std::invalid_argument("AlignerOptions::stand_in_weight must be in [1e-30, 1]");
  if (!(options_.frequency_warp >= kMinAlignWarp && options_.frequency_warp <= kMaxAlignWarp))
    throw std::invalid_argument("AlignerOptions::frequency_warp must be in [0.5, 2]");
  model_dir_ = options_.acoustic_model.empty() ? detail::default_acoustic_model() : options_.acoustic_model;
  detail::SphinxDecoder::PhoneSearch alignment;
  alignment.frequency_warp = options_.frequency_warp;  // the scorer reads the cepstra this one computes
  decoder_ = std::make_unique<detail::SphinxDecoder>(model_dir_, alignment);
}

PhoneAligner::~PhoneAligner() = default;

PhoneAlignment PhoneAligner::align_words(const Audio& audio, const Segments& words, const std::string& origin) {
  AudioReader reader(audio, origin);
  return align_words(reader, words, origin);
}

PhoneAlignment PhoneAligner::align_words(AudioReader& audio, const Segments& words, const std::string& origin) {
  std::vector<std::string> spoken;
  for (const auto& w : words)
    if (!is_silence_word(w.label)) spoken.push_back(w.label);
  auto variants = lookup(*dictionary_, spoken, origin);
  detail::AudioSummary summary;
  const auto ceps = checked_cepstra(*decoder_, audio, origin, &summary);
  const double duration = summary.duration();
  for (const auto& w : words)
    if (!is_silence_word(w.label) && w.end > duration + kEndTolerance)
      throw InputError(origin, "word '" + w.label + "' ends at " + std::to_string(w.end) +
                                   " s, after the audio's end (" + std::to_string(duration) + " s)");

  PhoneAlignment out;
  std::size_t k = 0;
  for (const auto& w : words) {
    double end = std::min(w.end, duration);
    if (is_silence_word(w.label)) {
      out.push_back({w.start, end, "SIL", "sil"});
      continue;
    }
    const auto& alts = variants[k++];
    ++stats_.words;
    // Inside its own span a word is only its phones (a stop's closure belongs to the stop,
    // and on the lips it is the stop); a widened retry span may start or end in silence.
    const std::string exact = jsgf(jsgf_alternatives(alts));
    const std::string padded = jsgf("[ sil ] " + jsgf_alternatives(alts) + " [ sil ]");
    const int b = static_cast<int>(std::lround(w.start * kDecoderRate));
    const int e = static_cast<int>(std::lround(end * kDecoderRate));
    auto fits = [&](const std::vector<detail::DecodedSegment>& segs) {
      auto p = spoken_phones(segs);
      return !p.empty() && std::find(alts.begin(), alts.end(), p) != alts.end();
    };
    auto segs = decoder_->decode_grammar(ceps, b, e, exact);
    if (!fits(segs)) {
      ++stats_.retried;
      segs = decoder_->decode_grammar(ceps, b - options_.retry_margin_frames, e + options_.retry_margin_frames, padded);
    }
    PhoneAlignment word_phones;
    if (fits(segs)) {
      for (const auto& d : segs) {
        PhoneSegment p = to_phone(d, w.label);
        p.start = std::clamp(p.start, w.start, end);  // the word's span is the constraint
        p.end = std::clamp(p.end, w.start, end);
        if (p.end > p.start) word_phones.push_back(std::move(p));
      }
      Pronunciation kept;
      for (const auto& p : word_phones)
        if (p.phone != "SIL") kept.push_back(p.phone);
      if (kept != spoken_phones(segs)) word_phones.clear();  // clipping swallowed a phone
    }
    if (word_phones.empty()) {
      ++stats_.uniform;
      const auto& pron = alts.front();
      const double step = (end - w.start) / pron.size();
      for (std::size_t i = 0; i < pron.size(); ++i)
        word_phones.push_back({w.start + i * step, w.start + (i + 1) * step, pron[i], w.label});
    }
    out.insert(out.end(), word_phones.begin(), word_phones.end());
  }
  return tidy(std::move(out));
}

namespace {

// Long utterances are aligned window by window (AlignerOptions::single_pass_seconds):
// PocketSphinx's FSG search visits every grammar state in every frame (fsg_history_end_frame),
// so one pass over a long transcript costs its duration times its length; a window's grammar
// holds only the words it can reach, so the cost is linear in the duration.
constexpr int kWindowFrames = 1000;  // each window decodes 10 s ...
constexpr int kCommitFrames = 600;   // ... and keeps what ends in its first 6 s
constexpr int kWindowSlack = 300;    // a window ends at the quietest of the 3 s before its end

// The frame of least energy (cepstrum c0) in [from, to).
int quietest_frame(const detail::Cepstra& ceps, int from, int to) {
  int best = std::max(from, 0);
  for (int t = best; t < to; ++t)
    if (ceps.row(t)[0] < ceps.row(best)[0]) best = t;
  return best;
}

// A decoded run: the segments of frames [begin, end) and, for each, the index of its word
// in the transcript (-1 for silence).
struct WordRun {
  std::vector<detail::DecodedSegment> segs;
  std::vector<long> word_of;
};

// Grammar of words [first, last): all of them in order with optional silence between, or,
// when `prefix`, any leading part of them (none at all included), so a window can end
// wherever its audio does.
std::string transcript_grammar(const std::vector<std::vector<Pronunciation>>& variants, std::size_t first,
                               std::size_t last, bool prefix, double stand_in_weight) {
  if (!prefix) {
    std::string body = "[ sil ]";
    for (std::size_t w = first; w < last; ++w) body += ' ' + word_or_stand_in(variants[w], stand_in_weight) + " [ sil ]";
    return jsgf(body);
  }
  std::string tail;
  for (std::size_t w = last; w-- > first;)
    tail = "[ " + word_or_stand_in(variants[w], stand_in_weight) + " [ sil ] " + tail + "]";
  return jsgf("[ sil ] " + tail);
}

// Names each decoded phone's word: the phones are one variant per word, in order, from word
// `first` on (all of words [first, last) unless `prefix`). Empty `segs` when no parse exists.
WordRun name_words(std::vector<detail::DecodedSegment> segs, const std::vector<std::vector<Pronunciation>>& variants,
                   std::size_t first, std::size_t last, bool prefix) {
  std::vector<std::size_t> speech;  // indices of non-silence segments
  for (std::size_t i = 0; i < segs.size(); ++i)
    if (!is_silence_word(segs[i].word)) speech.push_back(i);
  std::vector<long> word_of_speech(speech.size());
  auto stand_in = [&](std::size_t pos) { return detail::is_stand_in_word(segs[speech[pos]].word); };
  std::function<bool(std::size_t, std::size_t)> parse = [&](std::size_t pos, std::size_t w) -> bool {
    if (pos == speech.size() && (prefix || w == last)) return true;
    if (w == last) return false;
    if (pos < speech.size() && stand_in(pos)) {  // the word replaced by its stand-in
      word_of_speech[pos] = static_cast<long>(w);
      return parse(pos + 1, w + 1);
    }
    for (const auto& v : variants[w]) {
      if (pos + v.size() > speech.size()) continue;
      bool match = true;
      for (std::size_t j = 0; j < v.size() && match; ++j) match = to_upper(segs[speech[pos + j]].word) == v[j];
      if (!match) continue;
      for (std::size_t j = 0; j < v.size(); ++j) word_of_speech[pos + j] = static_cast<long>(w);
      if (parse(pos + v.size(), w + 1)) return true;
    }
    return false;
  };
  if (!parse(0, first)) return {};
  WordRun run;
  run.word_of.assign(segs.size(), -1);
  for (std::size_t k = 0; k < speech.size(); ++k) run.word_of[speech[k]] = word_of_speech[k];
  run.segs = std::move(segs);
  return run;
}

// How much of a window's run to keep: the segments before the cut (an index into run.segs).
// The cut falls at the start of the last silence that begins before the window's commit
// frame, else after the last word that ends before it; never inside or after the run's last
// word, whose end the window's edge may have forced. 0: nothing can be kept.
std::size_t commit_point(const WordRun& run, int commit_frame) {
  long last_word = -1;
  for (long w : run.word_of) last_word = std::max(last_word, w);
  std::size_t cut = 0;
  for (std::size_t i = 0; i < run.segs.size(); ++i) {
    if (run.segs[i].first_frame >= commit_frame || run.word_of[i] == last_word) break;
    const bool word_ends_here = run.word_of[i] >= 0 &&
                                (i + 1 == run.segs.size() || run.word_of[i + 1] != run.word_of[i]);
    if (run.word_of[i] < 0 && i > 0) cut = i;  // before this silence
    if (word_ends_here && run.segs[i].last_frame < commit_frame) cut = i + 1;
  }
  return cut;
}

// A transcript word as aligned: its segments [first, end) of the alignment, their frames.
struct AlignedWord {
  std::size_t word = 0;  // in the transcript
  std::size_t first = 0, end = 0;
  int first_frame = 0, end_frame = 0;  // 100 Hz, [first_frame, end_frame)
  bool stand_in = false;               // a stand-in took the word's place
  bool unmatched = false;
};

// "( aa | ae | ... | sil )" repeated: what any speech decodes as, the reference a word's
// forced score is measured against.
std::string phone_loop_grammar() {
  std::string phones;
  for (const auto phone : phone_set()) phones += (phones.empty() ? "" : " | ") + to_lower(phone);
  return "#JSGF V1.0;\ngrammar loop;\npublic <s> = <p>;\n<p> = ( " + phones + " ) [ <p> ];\n";
}

// Marks the words that do not fit their audio: a stand-in, or a word whose neighbourhood (it
// and kScoredNeighbours scored words either side) scores on average more than `threshold`
// a frame worse forced to its words than as any phones. One word alone says little (a short
// or mumbled one scores badly); a wrong or missing stretch of transcript throws the forced
// alignment off for several.
// Without a `scorer`, only the stand-ins.
void mark_unmatched(std::vector<AlignedWord>& aligned, const detail::Cepstra& ceps,
                    const std::vector<std::vector<Pronunciation>>& variants, double threshold,
                    detail::SphinxDecoder* scorer_ptr) {
  constexpr std::size_t kScoredNeighbours = 4;
  for (auto& a : aligned) a.unmatched = a.stand_in;
  if (!scorer_ptr) return;
  detail::SphinxDecoder& scorer = *scorer_ptr;
  scorer.reset();
  static const std::string loop = phone_loop_grammar();
  std::vector<std::size_t> scored;    // indices into `aligned`
  std::vector<double> gap, frames;    // free minus forced path score, and frames, per scored word
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    AlignedWord& a = aligned[i];
    if (a.stand_in) continue;
    if (scorer.decode_grammar(ceps, a.first_frame, a.end_frame, jsgf(jsgf_alternatives(variants[a.word]))).empty()) {
      a.unmatched = true;  // its own pronunciation has no path through its frames on its own
      continue;
    }
    const double forced = scorer.last_path_score();
    if (scorer.decode_grammar(ceps, a.first_frame, a.end_frame, loop).empty()) continue;  // too short to score
    const double free = scorer.last_path_score();
    scored.push_back(i);
    gap.push_back(free - forced);
    frames.push_back(a.end_frame - a.first_frame);
  }
  for (std::size_t k = 0; k < scored.size(); ++k) {
    const std::size_t from = k >= kScoredNeighbours ? k - kScoredNeighbours : 0;
    const std::size_t to = std::min(scored.size(), k + kScoredNeighbours + 1);
    double sum = 0, n = 0;
    for (std::size_t m = from; m < to; ++m) {
      sum += gap[m];
      n += frames[m];
    }
    if (sum > threshold * n) aligned[scored[k]].unmatched = true;
  }
}

// Words [first, first + count) of `words` for a warning: at most 12, then " ...".
std::string named_words(const std::vector<std::string>& words, std::size_t first, std::size_t count) {
  constexpr std::size_t kWordsNamed = 12;
  std::string text;
  for (std::size_t w = first; w < first + std::min(count, kWordsNamed); ++w) text += (text.empty() ? "" : " ") + words[w];
  return count > kWordsNamed ? text + " ..." : text;
}

// Labels the unmatched words' phones kUnmatchedWord (a stand-in's phone is SIL: none is
// known), warns of each stretch of them naming its words, and returns their number.
std::size_t label_unmatched(PhoneAlignment& out, const std::vector<AlignedWord>& aligned,
                            const std::vector<std::string>& words, const std::string& origin) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < aligned.size();) {
    if (!aligned[i].unmatched) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < aligned.size() && aligned[j + 1].unmatched) ++j;
    // The stretch's words are consecutive in the transcript: each aligned word follows the last.
    const std::string text = named_words(words, aligned[i].word, j + 1 - i);
    for (std::size_t k = i; k <= j; ++k)
      for (std::size_t seg = aligned[k].first; seg < aligned[k].end; ++seg) out[seg].word = kUnmatchedWord;
    logger().warn("{}: the transcript does not fit the audio from {:.2f} s to {:.2f} s ({} word(s): '{}'): that "
                  "speech is labelled {}",
                  origin, out[aligned[i].first].start, out[aligned[j].end - 1].end, j + 1 - i, text, kUnmatchedWord);
    count += j + 1 - i;
    i = j + 1;
  }
  return count;
}

// Warns of the transcript's last `count` words, not found before the audio's end (at
// `seconds`). With the audio after the last word that fits unmatched (`unmatched_tail` >= 0),
// or after a stretch that does not fit, that is the alignment lost rather than audio cut
// short, so the words from the last such stretch on are unmatched too.
void report_left_out(std::vector<AlignedWord>& aligned, const std::vector<std::string>& words, std::size_t count,
                     double unmatched_tail, double seconds, const std::string& origin) {
  const std::string text = named_words(words, words.size() - count, count);
  const auto last_unmatched = std::find_if(aligned.rbegin(), aligned.rend(), [](const AlignedWord& a) { return a.unmatched; });
  if (last_unmatched == aligned.rend() && unmatched_tail < 0) {
    logger().warn("{}: the audio ends before the transcript does: its last {} word(s) ('{}') left out", origin, count,
                  text);
    return;
  }
  for (auto it = aligned.rbegin(); it != last_unmatched; ++it) it->unmatched = true;
  if (unmatched_tail >= 0)
    logger().warn("{}: the audio from {:.2f} s to its end ({:.2f} s) fits none of the transcript's last {} word(s) "
                  "('{}'): they are left out, and that speech is labelled {}",
                  origin, unmatched_tail, seconds, count, text, kUnmatchedWord);
  else
    logger().warn("{}: the transcript's last {} word(s) ('{}') were not found before the audio's end, after a stretch "
                  "that does not fit it: left out",
                  origin, count, text);
}

// Whether the run's last phone is a stand-in (the transcript's last words unmatched).
bool ends_in_stand_ins(const WordRun& run) {
  for (std::size_t i = run.segs.size(); i-- > 0;)
    if (run.word_of[i] >= 0) return detail::is_stand_in_word(run.segs[i].word);
  return false;
}

// The last word a run matched by its pronunciation: the word (-1 if none), its last segment
// and that segment's last frame.
struct LastMatch {
  long word = -1;
  std::size_t seg = 0;
  int last_frame = -1;
};
LastMatch last_matched_word(const WordRun& run) {
  LastMatch last;
  for (std::size_t i = 0; i < run.segs.size(); ++i)
    if (run.word_of[i] >= 0 && !detail::is_stand_in_word(run.segs[i].word) && run.word_of[i] >= last.word)
      last = {run.word_of[i], i, run.segs[i].last_frame};
  return last;
}

}  // namespace

PhoneAlignment PhoneAligner::align_transcript(const Audio& audio, const std::vector<std::string>& words,
                                              const std::string& origin) {
  AudioReader reader(audio, origin);
  return align_transcript(reader, words, origin);
}

PhoneAlignment PhoneAligner::align_transcript(AudioReader& audio, const std::vector<std::string>& words,
                                              const std::string& origin) {
  if (words.empty()) throw InputError(origin, "empty transcript");
  auto variants = lookup(*dictionary_, words, origin);
  detail::AudioSummary summary;
  const auto ceps = checked_cepstra(*decoder_, audio, origin, &summary);
  stats_.words += words.size();
  const int frames = ceps.frames();
  // Words a window may hold: twice the utterance's mean rate, and some.
  const auto window_words =
      static_cast<std::size_t>(2.0 * words.size() * kWindowFrames / std::max(frames, 1)) + 10;

  PhoneAlignment out;
  std::vector<AlignedWord> aligned;
  auto append = [&](const WordRun& run, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      const long w = run.word_of[i];
      const bool stand_in = detail::is_stand_in_word(run.segs[i].word);
      out.push_back(to_phone(run.segs[i], w < 0 ? "sil" : words[w]));
      if (w < 0) continue;
      if (aligned.empty() || aligned.back().word != static_cast<std::size_t>(w) || aligned.back().end != out.size() - 1)
        aligned.push_back({static_cast<std::size_t>(w), out.size() - 1, out.size() - 1, run.segs[i].first_frame, 0,
                           stand_in});
      aligned.back().end = out.size();
      aligned.back().end_frame = run.segs[i].last_frame + 1;
    }
  };
  auto decode = [&](int begin, int end, std::size_t first, std::size_t last, bool prefix) {
    const std::string grammar = transcript_grammar(variants, first, last, prefix, options_.stand_in_weight);
    return name_words(decoder_->decode_grammar(ceps, begin, end, grammar), variants, first, last, prefix);
  };
  const int single_pass = static_cast<int>(std::lround(options_.single_pass_seconds * kDecoderRate));
  int begin = 0;
  std::size_t next_word = 0;
  while (next_word < words.size()) {
    if (frames - begin <= (begin == 0 ? std::max(single_pass, kWindowFrames) : kWindowFrames + kWindowSlack)) break;
    const std::size_t last = std::min(words.size(), next_word + window_words);
    // The search must end at a word boundary on the window's last frame: end it at the
    // quietest frame near the nominal end, and later if no path gets there.
    WordRun run;
    for (int nominal : {begin + kWindowFrames, begin + kWindowFrames + kWindowSlack}) {
      const int end = quietest_frame(ceps, nominal - kWindowSlack, std::min(nominal, frames)) + 1;
      run = decode(begin, end, next_word, last, true);
      if (!run.segs.empty()) break;
    }
    const std::size_t cut = run.segs.empty() ? 0 : commit_point(run, begin + kCommitFrames);
    if (cut > 0) {
      append(run, cut);
      for (std::size_t i = 0; i < cut; ++i) next_word = std::max<std::size_t>(next_word, run.word_of[i] + 1);
      begin = run.segs[cut].first_frame;
    } else if (!run.segs.empty() && run.word_of.front() < 0 && run.segs.front().last_frame >= begin + kCommitFrames) {
      out.push_back({begin / kDecoderRate, (begin + kCommitFrames) / kDecoderRate, "SIL", "sil"});  // a long pause
      begin += kCommitFrames;
    } else {
      break;  // no window decodes from here: the rest in one pass
    }
  }
  std::size_t left_out = 0;     // the transcript's last words, not found before the audio's end
  double unmatched_tail = -1;   // when >= 0: from here to the end the audio fits none of them
  if (next_word == words.size()) {  // the words ended before the audio
    out.push_back({begin / kDecoderRate, frames / kDecoderRate, "SIL", "sil"});
  } else {
    WordRun rest = decode(begin, frames, next_word, words.size(), false);
    if (rest.segs.empty() || ends_in_stand_ins(rest)) {
      // The words do not all fit the audio left: either it was cut short (an edited take ends
      // inside the transcript), when the last word that fits ends within kCutShortSeconds of
      // the end, or from the last word that fits on the audio says something else. Either
      // way the words that fit are kept and the others left out, rather than nothing at all
      // (or the last words squeezed into the end as stand-ins).
      WordRun cut = decode(begin, frames, next_word, words.size(), true);
      const LastMatch last = last_matched_word(cut);
      const bool found = last.word >= static_cast<long>(next_word) && !ends_in_stand_ins(cut);
      if (found && last.last_frame + kCutShortSeconds * kDecoderRate >= frames) {
        left_out = words.size() - (static_cast<std::size_t>(last.word) + 1);
        rest = std::move(cut);
      } else if (rest.segs.empty()) {
        const std::size_t keep = found ? last.seg + 1 : 0;
        append(cut, keep);
        left_out = words.size() - (found ? static_cast<std::size_t>(last.word) + 1 : next_word);
        unmatched_tail = found ? (last.last_frame + 1) / kDecoderRate : begin / kDecoderRate;
        rest = {};
        out.push_back({unmatched_tail, frames / kDecoderRate, "SIL", kUnmatchedWord});
      }
    }
    append(rest, rest.segs.size());
  }
  if (!scorer_ && options_.find_unmatched) {
    detail::SphinxDecoder::PhoneSearch scoring;
    scoring.all_senones = true;
    scorer_ = std::make_unique<detail::SphinxDecoder>(model_dir_, scoring);
  }
  mark_unmatched(aligned, ceps, variants, options_.unmatched_score, scorer_.get());
  if (std::all_of(aligned.begin(), aligned.end(), [](const AlignedWord& a) { return a.unmatched; }))
    throw InputError(origin, "the transcript could not be aligned to the audio (none of its words fits it)");
  if (left_out > 0) report_left_out(aligned, words, left_out, unmatched_tail, frames / kDecoderRate, origin);
  stats_.left_out += left_out;
  stats_.unmatched += label_unmatched(out, aligned, words, origin);
  return tidy(std::move(out));
}

PhoneRecognizer::PhoneRecognizer(RecognizerOptions options) : options_(std::move(options)) {
  const auto& o = options_;
  auto model = o.acoustic_model.empty() ? detail::default_acoustic_model() : o.acoustic_model;
  auto lm = o.phone_lm.empty() ? model.parent_path() / "en-us-phone.lm.bin" : o.phone_lm;
  decoder_ = std::make_unique<detail::SphinxDecoder>(
      model, detail::SphinxDecoder::PhoneSearch{lm, o.context_independent, o.language_weight, o.insertion_penalty});
}

PhoneRecognizer::~PhoneRecognizer() = default;

PhoneAlignment PhoneRecognizer::recognize(const Audio& audio, const std::string& origin) {
  AudioReader reader(audio, origin);
  return recognize(reader, origin);
}

PhoneAlignment PhoneRecognizer::recognize(AudioReader& audio, const std::string& origin) {
  detail::AudioSummary summary;
  const auto ceps = checked_cepstra(*decoder_, audio, origin, &summary);
  PhoneAlignment out;
  auto recognise = [&](int begin, int end) {
    for (const auto& d : decoder_->decode_phones(ceps, begin, end)) {
      PhoneSegment p = to_phone(d, "-");
      if (!is_phone(p.phone)) p.phone = "SIL";  // +NSN+, +SPN+ and other fillers
      if (p.phone == "SIL") p.word = "sil";
      out.push_back(std::move(p));
    }
  };
  constexpr int kWindow = 3000, kSlack = 500;  // 30 s windows ending in the quietest of their last 5 s
  const int frames = ceps.frames();
  int begin = 0;
  if (frames > std::lround(options_.single_pass_seconds * kDecoderRate))
    while (frames - begin > kWindow + kSlack) {
      const int end = quietest_frame(ceps, begin + kWindow - kSlack, begin + kWindow) + 1;
      recognise(begin, end);
      begin = end;
    }
  recognise(begin, frames);
  if (out.empty()) throw InputError(origin, "phone recognition produced no result");
  return tidy(std::move(out));
}

std::string transcript_alignment_key(const AlignerOptions& o) {
  // 1: stand-ins and unmatched words.
  return fmt::format("transcript1|w{}|s{}|u{}", o.single_pass_seconds, o.stand_in_weight,
                     o.find_unmatched ? o.unmatched_score : -1.0);
}

std::string alignment_warp_key(const AlignerOptions& o) {
  return o.frequency_warp == 1.0 ? "" : fmt::format("|vtln{}", o.frequency_warp);  // unwarped keys as before
}

std::vector<std::pair<std::string, Pronunciation>> words_and_phones(const PhoneAlignment& alignment) {
  std::vector<std::pair<std::string, Pronunciation>> out;
  bool open = false;
  for (const auto& p : alignment) {
    if (p.phone == "SIL") {
      open = false;
      continue;
    }
    // A new word starts after silence or when the word label changes.
    if (!open || out.back().first != p.word) out.push_back({p.word, {}});
    out.back().second.push_back(p.phone);
    open = true;
  }
  return out;
}

}  // namespace talkhead
