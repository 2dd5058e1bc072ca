#include "phonetics/aligner.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <cstdlib>

#include "core/error.hpp"
#include "core/text.hpp"
#include "corpus/label_files.hpp"
#include "phonetics/phones.hpp"
#include "phonetics/sphinx_decoder.hpp"

namespace talkhead {
namespace {

constexpr double kDecoderRate = 100.0;    // PocketSphinx frames per second
constexpr double kEndTolerance = 0.04;    // labels may overrun the audio by one video frame


void check_audio(const Audio& audio, const std::string& origin) {
  if (audio.sample_rate != 16000) throw InputError(origin, "alignment needs 16 kHz audio");
  if (audio.samples.empty()) throw InputError(origin, "no audio samples");
  float peak = 0;
  for (float s : audio.samples) peak = std::max(peak, std::abs(s));
  if (peak < 1.0f / 32768) throw InputError(origin, "audio is silent (all samples zero)");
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
  check_audio(audio, origin);
  std::vector<std::string> spoken;
  for (const auto& w : words)
    if (!is_silence_word(w.label)) {
      spoken.push_back(w.label);
      if (w.end > audio.duration() + kEndTolerance)
        throw InputError(origin, "word '" + w.label + "' ends at " + std::to_string(w.end) +
                                     " s, after the audio's end (" + std::to_string(audio.duration()) + " s)");
    }
  auto variants = lookup(*dictionary_, spoken, origin);
  auto ceps = decoder_->cepstra(audio);
  if (ceps.empty()) throw InputError(origin, "audio too short for the acoustic front end");

  PhoneAlignment out;
  std::size_t k = 0;
  for (const auto& w : words) {
    double end = std::min(w.end, audio.duration());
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

PhoneAlignment PhoneAligner::align_transcript(const Audio& audio, const std::vector<std::string>& words,
                                              const std::string& origin) {
  check_audio(audio, origin);
  if (words.empty()) throw InputError(origin, "empty transcript");
  auto variants = lookup(*dictionary_, words, origin);
  auto ceps = decoder_->cepstra(audio);
  if (ceps.empty()) throw InputError(origin, "audio too short for the acoustic front end");
  std::string body = "[ sil ]";
  for (const auto& alts : variants) {
    body += ' ';
    body += jsgf_alternatives(alts);
    body += " [ sil ]";
  }
  auto segs = decoder_->decode_grammar(ceps, 0, static_cast<int>(ceps.size()), jsgf(body));
  stats_.words += words.size();

  // The decoded phones are one variant per word in order; find which, to name each phone's word.
  std::vector<std::size_t> speech;  // indices of non-silence segments
  for (std::size_t i = 0; i < segs.size(); ++i)
    if (!is_silence_word(segs[i].word)) speech.push_back(i);
  std::vector<std::size_t> word_of(speech.size());
  std::function<bool(std::size_t, std::size_t)> parse = [&](std::size_t pos, std::size_t w) -> bool {
    if (w == words.size()) return pos == speech.size();
    for (const auto& v : variants[w]) {
      if (pos + v.size() > speech.size()) continue;
      bool match = true;
      for (std::size_t j = 0; j < v.size() && match; ++j) match = to_upper(segs[speech[pos + j]].word) == v[j];
      if (!match) continue;
      for (std::size_t j = 0; j < v.size(); ++j) word_of[pos + j] = w;
      if (parse(pos + v.size(), w + 1)) return true;
    }
    return false;
  };
  if (!parse(0, 0)) throw InputError(origin, "the transcript could not be aligned to the audio");
  PhoneAlignment out;
  std::size_t s = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    bool sil = is_silence_word(segs[i].word);
    out.push_back(to_phone(segs[i], sil ? "sil" : words[word_of[s]]));
    if (!sil) ++s;
  }
  return tidy(std::move(out));
}

PhoneRecognizer::PhoneRecognizer(RecognizerOptions options) {
  auto model = options.acoustic_model.empty() ? detail::default_acoustic_model() : options.acoustic_model;
  auto lm = options.phone_lm.empty() ? model.parent_path() / "en-us-phone.lm.bin" : options.phone_lm;
  decoder_ = std::make_unique<detail::SphinxDecoder>(
      model, detail::SphinxDecoder::PhoneSearch{lm, options.context_independent, options.language_weight,
                                                options.insertion_penalty});
}

PhoneRecognizer::~PhoneRecognizer() = default;

PhoneAlignment PhoneRecognizer::recognize(const Audio& audio, const std::string& origin) {
  check_audio(audio, origin);
  auto ceps = decoder_->cepstra(audio);
  if (ceps.empty()) throw InputError(origin, "audio too short for the acoustic front end");
  PhoneAlignment out;
  for (const auto& d : decoder_->decode_phones(ceps, 0, static_cast<int>(ceps.size()))) {
    PhoneSegment p = to_phone(d, "-");
    if (!is_phone(p.phone)) p.phone = "SIL";  // +NSN+, +SPN+ and other fillers
    if (p.phone == "SIL") p.word = "sil";
    out.push_back(std::move(p));
  }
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
