// Phone labels from speech: forced alignment (PocketSphinx) against word timings or a
// transcript, and phone recognition when there is no text at all.
//
// Contract: every function returns phone segments in seconds that are sorted, contiguous
// where the speech is, and labelled with normalised phones (phones.hpp); silence is "SIL" with
// word "sil"; speech a transcript does not describe has the word kUnmatchedWord
// (align_transcript). A PhoneAligner or PhoneRecognizer holds one decoder and is not thread-safe: use
// one per thread (construction loads the acoustic model, ~0.2 s).
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "corpus/labels.hpp"
#include "phonetics/phone_alignment.hpp"
#include "media/media.hpp"
#include "phonetics/dictionary.hpp"

namespace talkhead {

namespace detail { class SphinxDecoder; }

struct AlignerOptions {
  std::filesystem::path acoustic_model;  // empty: the installed en-us model
  // Frames added on each side of a word's span when its first decoding fails (100 Hz frames).
  int retry_margin_frames = 5;
  // A transcript of a longer utterance is aligned in overlapping 10 s windows, each keeping
  // what ends in its first 6 s (time linear in the duration; one pass grows with its square).
  double single_pass_seconds = 20.0;
  // A transcript's word may instead be decoded as the stand-in (the model's spoken noise,
  // sphinx_decoder.hpp) at this cost, against 1 for its own pronunciations, so that a
  // window's grammar has a path wherever its audio has time for its words; a stand-in is
  // unmatched (below), its phone SIL. In [1e-30, 1] (std::invalid_argument otherwise).
  double stand_in_weight = 1e-30;
  // A transcript's word is taken as not describing its audio (kUnmatchedWord, reported) when
  // it and its 4 scored neighbours either side score on average more than this a frame worse
  // forced to their words than decoded as any phones (PocketSphinx's scaled log units).
  double unmatched_score = 30.0;
  // Score the words at all (a second decoder, about twice the alignment's time). Off, only
  // stand-ins are unmatched: for animation, which moves the mouth alike either way (an
  // unmatched word keeps its phones) and is wanted fast; training needs the check.
  bool find_unmatched = true;
  // Vocal-tract-length normalisation of the audio before alignment (sphinxbase's
  // inverse_linear warp of the filterbank, 1 for none): above 1 a voice's frequencies read
  // lower, so a voice with higher formants than the acoustic model's (a woman's, a child's)
  // aligns better; below 1 a deeper one (docs/methods.md, "Which method for which voice").
  // In [kMinAlignWarp, kMaxAlignWarp] (std::invalid_argument otherwise).
  double frequency_warp = 1.0;
};
inline constexpr double kMinAlignWarp = 0.5, kMaxAlignWarp = 2.0;

// What happened while aligning, summed over calls.
struct AlignStats {
  std::size_t words = 0;
  std::size_t retried = 0;   // decoded only with a widened span
  std::size_t uniform = 0;   // no decoding fitted: phones spread evenly over the span
  std::size_t left_out = 0;  // transcript words after the end of the audio (align_transcript)
  std::size_t unmatched = 0;  // transcript words labelled kUnmatchedWord (align_transcript)
};

class PhoneAligner {
 public:
  PhoneAligner(std::shared_ptr<const PronouncingDictionary> dictionary, AlignerOptions options = {});
  ~PhoneAligner();

  // Aligns each word of `words` (GRID .align or any word-level segments; "sil"/"sp" are
  // silence) inside its own span, so the phones of a word never leave it. The grammar of a
  // word is its pronunciation variants with optional silence before and after.
  // Throws InputError(origin, ...) for a word missing from the dictionary, words past the end
  // of the audio, or silent audio.
  PhoneAlignment align_words(const Audio& audio, const Segments& words, const std::string& origin);
  // The same, the audio read a piece at a time (16 kHz): memory for the utterance's cepstra,
  // 5 KB a second, not for its samples.
  PhoneAlignment align_words(AudioReader& audio, const Segments& words, const std::string& origin);
  // Aligns a transcript over the whole utterance: the words in order, each as its variants
  // or a stand-in, optional silence between them (in windows past
  // options.single_pass_seconds). Words that do not fit their audio (unmatched_score, or a
  // stand-in) keep their times and get the word kUnmatchedWord, each stretch warned of
  // naming `origin`, its times and words (stats().unmatched counts them). Audio that ends
  // inside the transcript (cut short) keeps the words that fit when the last of them ends
  // within 0.5 s of the audio's end: the others are left out with a warning (stats().left_out
  // counts them), and when an unmatched stretch comes before them (the alignment lost, not
  // the audio short) the words from that stretch on are unmatched too. A transcript none of
  // whose words fits, or with no path at all, is an InputError.
  PhoneAlignment align_transcript(const Audio& audio, const std::vector<std::string>& words,
                                  const std::string& origin);
  PhoneAlignment align_transcript(AudioReader& audio, const std::vector<std::string>& words,
                                  const std::string& origin);

  const AlignStats& stats() const { return stats_; }

 private:
  std::shared_ptr<const PronouncingDictionary> dictionary_;
  AlignerOptions options_;
  std::filesystem::path model_dir_;
  std::unique_ptr<detail::SphinxDecoder> decoder_;
  std::unique_ptr<detail::SphinxDecoder> scorer_;  // all senones: comparable path scores
  AlignStats stats_;
};

struct RecognizerOptions {
  std::filesystem::path acoustic_model;  // empty: the installed en-us model
  std::filesystem::path phone_lm;        // empty: the model's en-us-phone.lm.bin
  bool context_independent = true;       // CI phones: 40x faster than triphones (docs/methods.md)
  double language_weight = 5.0;          // chosen on GRID validation.txt (docs/methods.md)
  double insertion_penalty = 1.0;        // phone insertion probability (PocketSphinx -pip)
  // Longer speech is recognised in 30 s windows, each ending at the quietest frame of its last
  // 5 s: one search over an hour grows by 0.02 MB a second of it (its history), a window's
  // is dropped when the window is done.
  double single_pass_seconds = 60.0;
};

class PhoneRecognizer {
 public:
  explicit PhoneRecognizer(RecognizerOptions options = {});
  ~PhoneRecognizer();
  // Phones with word "-"; fillers (noise, breath) become SIL.
  PhoneAlignment recognize(const Audio& audio, const std::string& origin);
  PhoneAlignment recognize(AudioReader& audio, const std::string& origin);

 private:
  RecognizerOptions options_;
  std::unique_ptr<detail::SphinxDecoder> decoder_;
};

// What decides a transcript's alignment beyond the dictionary and acoustic model, with the
// version of the rules, for cache keys.
std::string transcript_alignment_key(const AlignerOptions& options);
// What the frequency warp adds to any alignment's cache key ("" for none).
std::string alignment_warp_key(const AlignerOptions& options);

// The pronunciation the phones of each word form, word by word (silence excluded).
std::vector<std::pair<std::string, Pronunciation>> words_and_phones(const PhoneAlignment& alignment);

}  // namespace talkhead
