#include "phonetics/aligner.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <cstdlib>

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
  bool sil = is_silence_word(d.word);
  p.phone = sil ? "SIL" : to_upper(d.word);
  p.word = sil ? "sil" : word;
  return p;
}

// Merges neighbouring silences and closes sub-frame gaps, so the result is contiguous.
PhoneAlignment tidy(PhoneAlignment in) {
  PhoneAlignment out;
  for (auto& p : in) {
    if (p.end <= p.start) continue;
    if (!out.empty() && p.start < out.back().end) p.start = out.back().end;
    if (p.end <= p.start) continue;
    if (!out.empty() && out.back().phone == "SIL" && p.phone == "SIL") {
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
  auto model = options_.acoustic_model.empty() ? detail::default_acoustic_model() : options_.acoustic_model;
  decoder_ = std::make_unique<detail::SphinxDecoder>(model, detail::SphinxDecoder::PhoneSearch{});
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
                               std::size_t last, bool prefix) {
  if (!prefix) {
    std::string body = "[ sil ]";
    for (std::size_t w = first; w < last; ++w) body += ' ' + jsgf_alternatives(variants[w]) + " [ sil ]";
    return jsgf(body);
  }
  std::string tail;
  for (std::size_t w = last; w-- > first;) tail = "[ " + jsgf_alternatives(variants[w]) + " [ sil ] " + tail + "]";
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
  std::function<bool(std::size_t, std::size_t)> parse = [&](std::size_t pos, std::size_t w) -> bool {
    if (pos == speech.size() && (prefix || w == last)) return true;
    if (w == last) return false;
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
  auto append = [&](const WordRun& run, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i)
      out.push_back(to_phone(run.segs[i], run.word_of[i] < 0 ? "sil" : words[run.word_of[i]]));
  };
  auto decode = [&](int begin, int end, std::size_t first, std::size_t last, bool prefix) {
    return name_words(decoder_->decode_grammar(ceps, begin, end, transcript_grammar(variants, first, last, prefix)),
                      variants, first, last, prefix);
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
  if (next_word == words.size()) {  // the words ended before the audio
    out.push_back({begin / kDecoderRate, frames / kDecoderRate, "SIL", "sil"});
  } else {
    WordRun rest = decode(begin, frames, next_word, words.size(), false);
    if (rest.segs.empty()) {
      // Audio cut short (an edited take) ends inside the transcript: align the words that fit
      // and say which were left out, rather than nothing at all.
      // Only when some words fit and the last of them runs to within kCutShortSeconds of the
      // end: a transcript that does not match the audio stays an error.
      rest = decode(begin, frames, next_word, words.size(), true);
      std::size_t aligned = next_word;
      int last_word_end = -1;
      for (std::size_t i = 0; i < rest.segs.size(); ++i)
        if (rest.word_of[i] >= 0) {
          aligned = std::max<std::size_t>(aligned, static_cast<std::size_t>(rest.word_of[i]) + 1);
          last_word_end = rest.segs[i].last_frame;
        }
      if (aligned == next_word || last_word_end + kCutShortSeconds * kDecoderRate < frames)
        throw InputError(origin, "the transcript could not be aligned to the audio");
      std::string left;
      for (std::size_t w = aligned; w < words.size(); ++w) left += (left.empty() ? "" : " ") + words[w];
      stats_.left_out += words.size() - aligned;
      logger().warn("{}: the audio ends before the transcript does: its last {} word(s) ('{}') left out", origin,
                    words.size() - aligned, left);
    }
    append(rest, rest.segs.size());
  }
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
