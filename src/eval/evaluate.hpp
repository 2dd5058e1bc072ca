// Evaluation of synthesis methods on held-out sentences (section 5, Table 1).
//
// Contract: ground truth is each model's own AAM fitted to the sentence's video (cached) and
// pose-normalised; every method synthesises from the sentence's audio features and labels.
// Methods are named as TalkingHeadModel::methods(); requesting one no given model provides is
// an InputError. Sentences run in parallel; results do not depend on threads.
#pragma once
#include <string>
#include <vector>

#include "metrics/metrics.hpp"
#include "model/talking_head.hpp"

namespace talkhead {

struct Evaluation {
  std::vector<MethodSummary> methods;
  std::size_t sentences = 0;
  // What the summaries are made of, so that shards of one evaluation can be merged into it:
  // per method (as `methods`), per sentence (in the test's order) its score and seconds.
  std::vector<std::vector<SentenceScore>> scores;
  std::vector<std::vector<double>> seconds;
};

// The summaries of per-sentence scores and seconds (scores[j][i], seconds[j][i] of method
// names[j]): what evaluate() returns for them, so a merge of shards equals one run.
Evaluation summarise_evaluation(const std::vector<std::string>& names, std::vector<std::vector<SentenceScore>> scores,
                                std::vector<std::vector<double>> seconds);

// Each model's methods (all, when `methods` is empty) on the test sentences, against the fits
// of their media by the model's own AAM (cached; a media file shared by several utterances is
// fitted once). InputError naming the media for a sentence that fails.
Evaluation evaluate(const std::vector<const TalkingHeadModel*>& models, const std::vector<SentenceData>& test,
                    const std::vector<std::filesystem::path>& media, std::vector<std::string> methods,
                    const SynthesisOptions& base, const Cache& cache);

// The same against fits given: fits[m][i], model m's fit of sentence i, of its frames exactly
// (std::invalid_argument otherwise).
Evaluation evaluate(const std::vector<const TalkingHeadModel*>& models, const std::vector<SentenceData>& test,
                    const std::vector<std::filesystem::path>& media, std::vector<std::string> methods,
                    const SynthesisOptions& base, const std::vector<std::vector<SentenceFit>>& fits);

// Every method of `model` on validation sentences: with their aligned labels and, when
// `recognised` is not empty (the same sentences labelled by phone recognition), with those.
std::vector<MethodScore> score_methods(const TalkingHeadModel& model, const std::vector<SentenceData>& aligned,
                                       const std::vector<SentenceData>& recognised,
                                       const std::vector<std::filesystem::path>& media, const Cache& cache);

// Scores of one synthesis against a fit (exposed for tests and the synth command).
// With `labels` (one per frame), also the correlation over speech and over silence frames.
// Its lips (SentenceScore::lips) are the synthesis' mouth, placed with the fit's sentence
// offset and mean pose (mean_similarity: the pose of each frame follows the jaw), against
// dlib's own points on the video (SentenceFit::detected68), over the frames where a face was
// found; unknown when the AAM lacks a mouth point (48-67).
SentenceScore score(const TalkingHeadModel& model, const SentenceFit& fit, const Eigen::MatrixXd& features,
                    const std::vector<FrameLabel>& labels = {});

// A track of 68-point shapes (one per frame of the fit; only 48-67 are read) against the
// fit's dlib points, with speech frames by `labels` (phones other than SIL; none when the
// labels are not one per frame); unknown when the lengths differ.
LipScore lips_against_tracks(const std::vector<LipPoints>& track, const SentenceFit& fit,
                             const std::vector<FrameLabel>& labels = {});
// The AAM fit's own lips against dlib's, placed as a synthesis is (the fit's parameters at the
// sentence's mean pose): what a synthesis that reproduced the fit exactly would score, the
// ceiling of one through this AAM. Unknown when the AAM lacks a mouth point.
LipScore fit_lips(const AppearanceModel& aam, const SentenceFit& fit, const std::vector<FrameLabel>& labels = {});

}  // namespace talkhead
