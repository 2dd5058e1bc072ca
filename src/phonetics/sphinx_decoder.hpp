// Internal: one PocketSphinx decoder (not thread-safe: one per thread), configured for
// phone-level work with the en-us acoustic model. Used by PhoneAligner and PhoneRecognizer.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "media/media.hpp"

struct ps_decoder_s;

namespace talkhead::detail {

// Sphinx cepstra of a whole utterance at 100 frames/s, mean-normalised over the utterance,
// kept flat (13 floats a frame: 5.2 KB per second of speech, 19 MB an hour).
struct Cepstra {
  int ncep = 13;
  std::vector<float> values;  // frames x ncep, row-major
  int frames() const { return ncep > 0 ? static_cast<int>(values.size() / static_cast<std::size_t>(ncep)) : 0; }
  bool empty() const { return values.empty(); }
  const float* row(int t) const { return values.data() + static_cast<std::size_t>(t) * ncep; }
};

// What the cepstra were computed from, for the checks the labellers make.
struct AudioSummary {
  std::size_t samples = 0;
  int sample_rate = 0;
  float peak = 0;  // largest |sample|
  double duration() const { return sample_rate > 0 ? static_cast<double>(samples) / sample_rate : 0.0; }
};

struct DecodedSegment {
  int first_frame = 0;  // 100 Hz frames, inclusive
  int last_frame = 0;   // inclusive
  std::string word;     // phone-word, "sil", or a filler such as "<sil>" / "+NSN+"
};

class SphinxDecoder {
 public:
  // model_dir: PocketSphinx acoustic model; phones.lm: if not empty, an allphone search over
  // this phone language model replaces grammars.
  struct PhoneSearch {
    std::filesystem::path lm;  // empty: grammar decoding only
    bool ci_phones = true;
    double language_weight = 5.0, insertion_penalty = 1.0;
    // Every senone scored in every frame, not only the active ones': path scores of
    // different grammars over the same frames are then comparable (PocketSphinx scores a
    // frame against its best scored senone). Slower; off for alignment itself, whose labels it
    // changes at near-ties.
    bool all_senones = false;
    // The front end's vocal-tract-length warp (sphinxbase's inverse_linear, as
    // audio/mfcc.hpp's MfccOptions::frequency_warp), 1 for none: above 1, cepstra() of a
    // voice with higher formants than the acoustic model's speakers read nearer theirs.
    double frequency_warp = 1.0;
  };
  SphinxDecoder(const std::filesystem::path& model_dir, const PhoneSearch& phones);
  ~SphinxDecoder();

  SphinxDecoder(const SphinxDecoder&) = delete;
  SphinxDecoder& operator=(const SphinxDecoder&) = delete;

  // 16 kHz mono audio -> cepstra with the model's own front end; CMN over the whole utterance,
  // so that a part of it can be decoded with the statistics of the whole. Every utterance
  // starts here, so this is where a decoder that has worked before is rebuilt as new:
  // PocketSphinx carries state from one utterance to the next (a sentence's labels were
  // measured to change with what the same decoder had decoded before: tests/phonetics/
  // history_test.cpp). Costs one model load (docs/performance.md), none for a decoder's first utterance.
  // The audio is read a piece at a time (memory for a piece and the cepstra, not the track);
  // `summary` receives its sample count, rate and peak. The reader's InputErrors pass through.
  Cepstra cepstra(AudioReader& audio, AudioSummary* summary);
  // Rebuilds a decoder that has decoded before (what cepstra() does first), for one that
  // decodes cepstra another decoder computed: an utterance's scores then do not depend on
  // what the decoder decoded before.
  void reset() { rebuild_if_used(); }
  // Decodes frames [begin, end) against the JSGF grammar (phone-words "aa".."zh", "sil").
  // Returns an empty vector when no path reaches the grammar's end.
  std::vector<DecodedSegment> decode_grammar(const Cepstra& ceps, int begin, int end, const std::string& jsgf);
  // The path score of the last decoding that found one (acoustic and grammar, PocketSphinx's
  // scaled log units): comparable between grammars over the same frames with all_senones.
  int last_path_score() const { return last_score_; }
  // Allphone decoding of frames [begin, end).
  std::vector<DecodedSegment> decode_phones(const Cepstra& ceps, int begin, int end);

 private:
  void init();
  void rebuild_if_used();
  std::vector<DecodedSegment> run(const Cepstra& ceps, int begin, int end);
  std::filesystem::path model_dir_;
  PhoneSearch search_;
  bool used_ = false;
  ps_decoder_s* ps_ = nullptr;
  int ncep_ = 13;
  int last_score_ = 0;
};

// Grammar decoders also know the word "_spn", the acoustic model's spoken noise (+SPN+): a
// grammar's stand-in for speech its words do not describe.
inline constexpr const char* kStandInWord = "_spn";
inline bool is_stand_in_word(const std::string& word) { return word == kStandInWord; }

// The PocketSphinx en-us acoustic model directory ($TALKHEAD_SPHINX_MODEL overrides);
// throws InputError if it is not installed.
std::filesystem::path default_acoustic_model();

}  // namespace talkhead::detail
