// How much a training set holds: minutes of speech, and which phones and visemes it covers.
//
// Contract: data_coverage counts the frames of `sentences` whose label is a phone other than
// SIL (sentences without labels add frames but no speech); a phone or viseme is covered when
// one such frame carries it. Deterministic, independent of the order of the sentences.
#pragma once
#include <string>
#include <vector>

#include "frontend/frontend.hpp"

namespace talkhead {

struct DataCoverage {
  double seconds = 0;         // every frame
  double speech_seconds = 0;  // frames labelled with a phone other than SIL
  std::vector<std::string> phones_missing;   // speech phones of phone_set() never seen, in its order
  std::size_t phones = 0, visemes = 0;        // speech phones and visemes seen (of 39 and of 12)
};

DataCoverage data_coverage(const std::vector<SentenceData>& sentences);

// Below this much speech a trained model's mouth follows the words markedly worse: on the
// measured curve of validation ACC against minutes of training speech (docs/recordings.md),
// where the default method falls more than 0.03 under its ACC with GRID's 250 training
// sentences (6.2 minutes of speech), interpolated between 1.9 and 3.9 minutes.
inline constexpr double kMinSpeechMinutes = 3.5;

// One training file's speech, as training reports it for each file (a take without speech,
// or one its transcript fits only in part, shows there).
struct FileSpeech {
  std::string name;
  double seconds = 0, speech_seconds = 0;
  double unmatched_seconds = 0;  // labelled kUnmatchedWord: speech its transcript does not describe
};
std::vector<FileSpeech> file_speech(const std::vector<SentenceData>& files);

// Under this share of its time in speech a file is reported: a GRID sentence is about half
// speech, a take of dialogue more.
inline constexpr double kMinSpeechShare = 0.05;

// "NAME: ..." for a file of less speech than kMinSpeechShare of its time, or with speech its
// transcript does not describe (whose utterances training leaves out), else "".
std::string file_speech_warning(const FileSpeech& file);

// The warning training gives for `coverage` ("" when there is enough): too little speech, or
// visemes never seen.
std::string coverage_warning(const DataCoverage& coverage);

}  // namespace talkhead
