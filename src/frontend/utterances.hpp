// Long recordings as utterances: what training counts in.
//
// A file up to kWholeUtteranceFrames long (a GRID sentence, a line of dialogue) is one
// utterance. A longer one (a take of a minute or more) is cut inside its pauses: runs of at
// least kMinPauseFrames frames labelled SIL (silence of the forced alignment with a
// transcript, of the phone recogniser without one), each cut at the middle of its pause, so
// every utterance keeps half a pause of silence at each end. Cuts closer than
// kMinUtteranceFrames to the previous cut or to the end are skipped; a stretch without pauses
// stays one utterance however long it is.
//
// Contract: utterance_spans() covers [0, labels.size()) with consecutive, non-empty spans, in
// order; it depends on the labels alone (deterministic, no cache of its own needed: it is
// recomputed from cached labels). cut_into_utterances() replaces each sentence (and its fit,
// when given) by its utterances, names "NAME@FIRST" (FIRST: the first frame, 6 digits) for a
// file cut in several, media and positions repeated.
#pragma once
#include <cstddef>
#include <vector>

#include "frontend/frontend.hpp"
#include "frontend/visual.hpp"

namespace talkhead {

inline constexpr std::size_t kWholeUtteranceFrames = 250;  // 10 s at 25 Hz
inline constexpr std::size_t kMinPauseFrames = 5;          // 0.2 s
inline constexpr std::size_t kMinUtteranceFrames = 50;     // 2 s

// What training says when it has fewer than two utterances.
inline constexpr const char* kTooFewUtterances = "at least 2 training sentences or utterances are needed";

struct UtteranceSpan {
  std::size_t first = 0, frames = 0;
};

std::vector<UtteranceSpan> utterance_spans(const std::vector<FrameLabel>& labels);

// The number of utterances of the sentences (what the 2-sentence minimum of training counts).
std::size_t utterance_count(const std::vector<SentenceData>& sentences);

// Requires one label and one feature row per frame and `fits`, when not null, one fit per
// sentence of `split` with one entry per frame (std::invalid_argument otherwise).
void cut_into_utterances(PreparedSplit& split, std::vector<SentenceFit>* fits);

}  // namespace talkhead
