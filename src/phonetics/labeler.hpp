// Phone labels of one utterance from whatever its user has: a phone-level label file, word
// timings, a transcript, or nothing (phone recognition).
//
// Contract: label() returns a tidy PhoneAlignment (phone_alignment.hpp) or throws InputError
// naming the label file (or the media, for transcript and recognition problems). A Labeler
// loads the dictionary and decoders on first use and is not thread-safe: one per thread.
#pragma once
#include <memory>
#include <string>

#include "phonetics/aligner.hpp"

namespace talkhead {

struct LabelSource {
  enum class Kind { align, lab, textgrid, transcript, recognize };
  Kind kind = Kind::recognize;
  std::string value;  // label file path, or the transcript text

  // A label file: kind from its extension (.align, .lab, .TextGrid).
  static LabelSource from_file(const std::filesystem::path& path);
  // A plain transcript file's words (read_transcript: InputError naming it when it has none).
  static LabelSource from_transcript_file(const std::filesystem::path& path);
  // Stable text identifying the source's kind and content, for cache keys.
  std::string describe() const;
};

struct LabelerOptions {
  std::filesystem::path dictionary;  // empty: PronouncingDictionary::default_path()
  AlignerOptions aligner;
  RecognizerOptions recognizer;
};

class Labeler {
 public:
  explicit Labeler(LabelerOptions options = {});
  ~Labeler();
  PhoneAlignment label(const Audio& audio, const LabelSource& source, const std::string& media_origin);
  // The same, the audio (16 kHz) read a piece at a time: memory for the decoder's cepstra
  // (5 KB per second of speech), not for the samples. A label file's source reads none.
  PhoneAlignment label(AudioReader& audio, const LabelSource& source, const std::string& media_origin);
  const AlignStats& align_stats() const;

 private:
  LabelerOptions options_;
  std::shared_ptr<const PronouncingDictionary> dictionary_;
  std::unique_ptr<PhoneAligner> aligner_;
  std::unique_ptr<PhoneRecognizer> recognizer_;
  AlignStats no_stats_;
};

// The dictionary at `path` (default one if empty), loaded once per process and shared.
std::shared_ptr<const PronouncingDictionary> shared_dictionary(const std::filesystem::path& path = {});

}  // namespace talkhead
