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
#include <string>
#include <vector>

namespace talkhead {

double mse(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth);
double mean_correlation(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth);
double normalised_mse(const Eigen::MatrixXd& synthesis, const Eigen::MatrixXd& truth);

struct SentenceScore {
  double mse = 0, cc = 0, nmse = 0, lip_rmse_px = 0;
};

struct MethodSummary {
  std::string name;
  std::size_t sentences = 0;
  double amse = 0, amse_sd = 0, acc = 0, acc_sd = 0, nmse = 0, lip_rmse_px = 0;
  double synthesis_seconds = 0;  // total over sentences, one core each
};

// Means and (sample) standard deviations over sentences.
MethodSummary summarise(const std::string& name, const std::vector<SentenceScore>& scores);

}  // namespace talkhead
