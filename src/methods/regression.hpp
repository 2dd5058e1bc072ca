// The linear methods: mean-face (the training mean of the visual features, every frame) and
// ridge regression from a window of +-k frames of inputs to the visual features,
// window-regression on the MFCC, phone-regression on one-hot phones. The window half-width k
// and the ridge penalty are chosen on the validation sentences (the lowest MSE over a grid),
// then the regression is refitted on all training sentences; without validation sentences,
// k = 3 and lambda = 10.
//
// Contract: as Method; `name` is "window-regression" or "phone-regression". The read_*
// functions read a record after its name and fail (InputError naming the file) on bad sizes.
#pragma once
#include <string>

#include "methods/method.hpp"

namespace talkhead {

MethodPtr train_mean_face(const MethodTrainingData& train);
MethodPtr read_mean_face(BinaryReader& r);
MethodPtr train_regression(const std::string& name, const MethodTrainingData& train,
                           const MethodTrainingData& validation);
MethodPtr read_regression(const std::string& name, BinaryReader& r);

// Ridge regression with an unpenalised intercept: W minimising |[1 X] W - Z|^2 + lambda |W_x|^2.
// Requires X.rows() == Z.rows() >= 1 (std::invalid_argument otherwise).
Eigen::MatrixXd ridge(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Z, double lambda);

// The same regression for many penalties: the centred products are formed once, and
// solve(lambda) equals ridge(X, Z, lambda) exactly.
class RidgeProblem {
 public:
  RidgeProblem(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Z);
  Eigen::MatrixXd solve(double lambda) const;

 private:
  Eigen::RowVectorXd mx_, mz_;
  Eigen::MatrixXd gram_, cross_;
};

}  // namespace talkhead
