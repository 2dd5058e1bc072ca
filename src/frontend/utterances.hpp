// Long recordings as utterances: what training counts in.
//
// A file up to kWholeUtteranceFrames long (a GRID sentence, a line of dialogue) is one
// utterance. A longer one (a take of a minute or more) is cut inside its pauses: runs of at
// least kMinPauseFrames frames labelled SIL (silence of the forced alignment with a
// transcript, of the phone recogniser without one), each cut at the middle of its pause, so
// every utterance keeps half a pause of silence at each end, or, when the video is known
// (its fit), at a jump cut inside the pause: the frame where the face's points jump by at
// least kJumpCutShare of the face's size (an edit joining two recordings; the face moves
// less than a third of that from frame to frame in a pause), so that no utterance holds the
// frames of two recordings. Cuts closer than kMinUtteranceFrames to the previous cut or to
// the end are skipped; a stretch without pauses stays one utterance however long it is.
//
// Contract: utterance_spans() covers [0, labels.size()) with consecutive, non-empty spans, in
// order; it depends on the labels and the jumps alone (deterministic, no cache of its own
// needed: it is recomputed from cached labels and fits). cut_into_utterances() replaces each
// sentence (and its fit, when given) by its utterances, names "NAME@FIRST" (FIRST: the first
// frame, 6 digits) for a file cut in several, media and positions repeated, and leaves out
// those with unmatched speech (has_unmatched_speech()).
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "frontend/frontend.hpp"
#include "frontend/visual.hpp"

namespace talkhead {

inline constexpr std::size_t kWholeUtteranceFrames = 250;  // 10 s at 25 Hz
inline constexpr std::size_t kMinPauseFrames = 5;          // 0.2 s
inline constexpr std::size_t kMinUtteranceFrames = 50;     // 2 s
inline constexpr double kJumpCutShare = 0.04;              // of the face's RMS point spread

// What training says when it has fewer than two utterances.
inline constexpr const char* kTooFewUtterances = "at least 2 training sentences or utterances are needed";

struct UtteranceSpan {
  std::size_t first = 0, frames = 0;
};

// `jumps`: face_jumps() of the sentence's fit, or empty (cuts at the middle of pauses).
std::vector<UtteranceSpan> utterance_spans(const std::vector<FrameLabel>& labels, const std::vector<double>& jumps = {});

// Per frame: the mean distance its face's points (dlib's, as tracked) moved from the frame
// before, over the face's RMS point spread; 0 for the first frame and where either frame has
// no face.
std::vector<double> face_jumps(const SentenceFit& fit);

// Each sentence's spans by its name: from its labels, and its fit's jumps when `fits` is
// given (one per sentence; std::invalid_argument otherwise).
using UtteranceCuts = std::map<std::string, std::vector<UtteranceSpan>>;
UtteranceCuts utterance_cuts(const PreparedSplit& split, const std::vector<SentenceFit>* fits);

// The number of utterances of the sentences training keeps (what its 2-sentence minimum
// counts): all but those with unmatched speech.
std::size_t utterance_count(const std::vector<SentenceData>& sentences);

// Whether frames [s.first, s.first + s.frames) hold a frame labelled kUnmatchedWord: speech
// the transcript it was aligned to does not describe (phonetics/aligner.hpp). Such an
// utterance's labels are not the words spoken, so training leaves it out.
bool has_unmatched_speech(const std::vector<FrameLabel>& labels, const UtteranceSpan& s);

// Requires one label and one feature row per frame and `fits`, when not null, one fit per
// sentence of `split` with one entry per frame (std::invalid_argument otherwise). Each
// utterance's first_frame is its place in its media. Cut where `cuts` says (the recognised
// labels of a take cut as its aligned ones; a sentence not there, or of another length, is
// left out), or by utterance_cuts(split, fits).
void cut_into_utterances(PreparedSplit& split, std::vector<SentenceFit>* fits, const UtteranceCuts* cuts = nullptr);

// Frames [s.first, s.first + s.frames) of a fit; std::invalid_argument past its end.
SentenceFit piece_of(const SentenceFit& fit, const UtteranceSpan& s);

// Validation held out of training data without a validation split: kHeldOutShare of the
// names (rounded, at least 2) when there are at least kMinSentencesToHoldOut, those whose hash
// of the seed and their name is smallest, so the choice is the same on every machine and
// moves by at most one or two when names are added. Fewer: none.
inline constexpr double kHeldOutShare = 0.1;
inline constexpr std::size_t kMinSentencesToHoldOut = 20;
// The positions in `names` held out, increasing.
std::vector<std::size_t> held_out_indices(const std::vector<std::string>& names, std::uint64_t seed);

// The utterances of `split` held_out_indices() chooses by their names, moved out of it (and
// their fits from `fits` into `held_fits`, when `fits` is given: one per utterance).
PreparedSplit hold_out_utterances(PreparedSplit& split, std::vector<SentenceFit>* fits,
                                  std::vector<SentenceFit>* held_fits, std::uint64_t seed);

}  // namespace talkhead
