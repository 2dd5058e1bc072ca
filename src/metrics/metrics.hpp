// Evaluation measures of synthesised visual features against ground truth (the paper's
// Table 1 and two more).
//
// Contract: matrices are frames x parameters, of equal shape, at least one frame. mse is the
// mean over frames and parameters of the squared difference; correlation is Pearson's r per
// parameter over frames, averaged over parameters, counting 0 for a parameter where either
// side is constant (so a constant prediction scores 0); nmse divides each parameter's MSE by
// the ground truth's variance over the sentence (parameters with zero variance are skipped).
#pragma once
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "metrics/lip_measures.hpp"

namespace talkhead {

double mse(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth);
double mean_correlation(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth);
// Pearson's r of every parameter (0 where either side is constant); mean_correlation is its mean.
Eigen::VectorXd correlation_by_param(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth);
// mean_correlation over the frames where `use` is true (use.size() == rows); NaN when fewer
// than 3 frames are used, so a sentence without such frames does not count.
double mean_correlation_over(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth,
                             const std::vector<bool>& use);
double normalised_mse(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth);

struct SentenceScore {
  double mse = 0, cc = 0, nmse = 0, lip_rmse_px = 0;
  Eigen::VectorXd cc_by_param;  // r per parameter (may be empty)
  // r over speech frames and over silence frames (by the sentence's phone labels); NaN when
  // unknown or too few frames.
  double cc_speech = std::numeric_limits<double>::quiet_NaN(), cc_silence = std::numeric_limits<double>::quiet_NaN();
  // The synthesis' lips against dlib's tracks of the real video (lip_measures.hpp); unknown
  // where the sentence has no such track.
  LipScore lips;
};

struct MethodSummary {
  std::string name;
  std::size_t sentences = 0;
  double amse = 0, amse_sd = 0, acc = 0, acc_sd = 0, nmse = 0, lip_rmse_px = 0;
  std::vector<double> acc_by_param;     // mean over sentences of each parameter's r
  double acc_speech = 0, acc_silence = 0;  // means over the sentences where they are defined
  // Means over the sentences where they are defined (NaN where none is): LipScore's fields.
  LipScore lips;
  double synthesis_seconds = 0;  // total over sentences, one core each
};

// Means and (sample) standard deviations over sentences.
MethodSummary summarise(const std::string& name, const std::vector<SentenceScore>& scores);

}  // namespace talkhead
