// The per-sentence inputs of every later stage: MFCC rows and phone labels, one per 25 Hz
// video frame, computed once and cached.
//
// Contract: sentence() returns features with exactly `frames` rows and `frames` labels, or
// throws InputError naming the offending file. The cache key covers the media file's bytes,
// the label source's kind and bytes, and every setting, so a changed input or setting is
// recomputed. prepare() runs sentences in parallel (one Labeler per thread); its results do
// not depend on the thread count.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "audio/mfcc.hpp"
#include "audio/voice_shift.hpp"
#include "core/cache.hpp"
#include "corpus/corpus.hpp"
#include "phonetics/labeler.hpp"

namespace talkhead {

struct SentenceData {
  std::string name;
  std::size_t frames = 0;        // 25 Hz video frames
  FeatureMatrix audio;           // frames x MFCC coefficients
  std::vector<FrameLabel> labels;  // frames
  std::string label_source;      // "align", "lab", "textgrid", "transcript" or "recognize"
  double seconds = 0;            // the audio's duration (not cached: 0 for a cached sentence)
  std::size_t first_frame = 0;   // where it starts in its media (an utterance cut from a take)
  // `audio` again as the MFCC of other voices (FrontEndOptions::voice_shifts): of every voice,
  // in order, for a file longer than one utterance (its utterances learn in different ones);
  // else of the one voice its utterance learns in (voice_of()).
  std::vector<FeatureMatrix> other_voices;
};

struct FrontEndOptions {
  MfccOptions mfcc;
  LabelerOptions labeler;
  bool recognize_unlabelled = true;  // sentences with no label file: phone recognition
  // Other voices of the speaker, for training: FrontEnd::sentence() also gives the MFCC of
  // the sentence's audio shifted (audio/voice_shift.hpp) into the voice of these its utterance
  // learns in, or into each of them for a file longer than one utterance (SentenceData::
  // other_voices), cached apart from the labels, so asking for voices leaves the sentence's
  // own entry as it was. Empty: none.
  std::vector<VoiceShift> voice_shifts;
  std::uint64_t voice_seed = 1;  // chooses each utterance's voice (voice_of())
};

// The voice, of `voices`, that the utterance named `name` learns in: by a hash of the seed and
// its name, the same on every machine.
std::size_t voice_of(const std::string& name, std::uint64_t seed, std::size_t voices);

// The label source a sentence of a corpus has, best first: .lab, .TextGrid, .align,
// transcript, else recognition (or nullopt when recognize_unlabelled is off).
std::optional<LabelSource> label_source_of(const SentenceFiles& s, bool recognize_unlabelled);

class FrontEnd {
 public:
  FrontEnd(FrontEndOptions options, Cache cache);
  // One sentence (uses this thread's Labeler; not thread-safe on one FrontEnd), with its
  // other_voices when the options ask for voice shifts.
  SentenceData sentence(const SentenceFiles& s);
  // From media plus an explicit label source (synthesis input); not cached.
  SentenceData media(const MediaSource& media, const LabelSource& source);

  std::size_t cache_hits() const { return hits_; }

 private:
  std::string key_of(const SentenceFiles& s, const LabelSource& source) const;
  SentenceData compute(const MediaSource& media, const LabelSource& source, const std::string& name);
  void add_other_voices(SentenceData& d, const std::filesystem::path& media);
  FrontEndOptions options_;
  Cache cache_;
  Labeler labeler_;
  std::size_t hits_ = 0;
};

struct PrepareReport {
  std::vector<SentenceData> sentences;  // in input order, bad ones left out
  std::vector<std::string> skipped;     // "FILE: problem" per sentence left out
  std::size_t cache_hits = 0;
};

// All sentences, in parallel, with a progress bar. A bad sentence throws its InputError
// unless skip_bad, which records it in `skipped` instead.
PrepareReport prepare(const std::vector<SentenceFiles>& sentences, const FrontEndOptions& options,
                      const Cache& cache, bool skip_bad);

// Sentences of a split prepared for training or evaluation (pipeline/prepared_split.hpp):
// their features and labels, and their media files in the same order.
struct PreparedSplit {
  std::vector<SentenceData> sentences;
  std::vector<std::filesystem::path> media;
  std::vector<std::size_t> positions;  // each sentence's place in the whole split (or corpus)
  std::vector<std::string> skipped;    // "FILE: problem" per sentence left out
};

// Its bytes, exactly (what a task hands on, core/task_graph.hpp); read back with InputError
// naming `origin` for bytes that are not such a record.
std::string serialise(const PreparedSplit& p);
PreparedSplit deserialise_prepared(std::string_view bytes, const std::string& origin);

// Cache serialisation (exposed for tests).
std::string serialise(const SentenceData& d);
SentenceData deserialise(const std::string& bytes, const std::string& origin);

}  // namespace talkhead
