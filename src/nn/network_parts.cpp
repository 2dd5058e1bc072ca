#include "nn/network_parts.hpp"

#include "core/error.hpp"
#include "core/log.hpp"

namespace talkhead::nn::detail {

std::mutex& dlib_rand_mutex() {
  static std::mutex m;
  return m;
}

TargetScale TargetScale::of(const std::vector<Eigen::MatrixXd>& targets) {
  TargetScale s;
  const Eigen::Index P = targets.at(0).cols();
  Eigen::Index frames = 0;
  s.mean = Eigen::RowVectorXd::Zero(P);
  for (const auto& z : targets) {
    s.mean += z.colwise().sum();
    frames += z.rows();
  }
  s.mean /= static_cast<double>(frames);
  Eigen::RowVectorXd var = Eigen::RowVectorXd::Zero(P);
  for (const auto& z : targets) var += (z.rowwise() - s.mean).array().square().colwise().sum().matrix();
  s.sd = (var / static_cast<double>(frames)).array().sqrt().max(1e-12);
  for (Eigen::Index c = 0; c < P; ++c)
    if (s.sd(c) <= 1e-12) s.sd(c) = 1;
  return s;
}

Eigen::MatrixXd TargetScale::standardise(const Eigen::MatrixXd& z) const {
  return (z.rowwise() - mean).array().rowwise() / sd.array();
}

Eigen::MatrixXd TargetScale::unstandardise(const Eigen::MatrixXd& z) const {
  return (z.array().rowwise() * sd.array()).rowwise() + mean.array();
}

void TargetScale::write(BinaryWriter& w) const {
  w.put_matrix(mean);
  w.put_matrix(sd);
}

TargetScale TargetScale::read(BinaryReader& r, Eigen::Index outputs) {
  TargetScale s;
  r.matrix_into(s.mean);
  r.matrix_into(s.sd);
  if (s.mean.size() != outputs || s.sd.size() != outputs || (s.sd.array() <= 0).any())
    r.fail("has a bad network output scale");
  return s;
}

bool EarlyStopping::record(int epoch, double mse) {
  report_.epochs = epoch;
  logger().debug("network epoch {}: held-out mse {:.6g}", epoch, mse);
  if (!(mse < best_)) return false;
  best_ = mse;
  report_.best_epoch = epoch;
  report_.best_heldout_mse = mse;
  return true;
}

namespace {

void check_pairs(const std::vector<Eigen::MatrixXd>& x, const std::vector<Eigen::MatrixXd>& z, const std::string& what) {
  if (x.empty() || x.size() != z.size()) throw InputError("network training", "no " + what + " sentences");
  if (x[0].cols() == 0 || z[0].cols() == 0) throw InputError("network training", what + " sentences have no values");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i].rows() == 0 || x[i].rows() != z[i].rows() || x[i].cols() != x[0].cols() || z[i].cols() != z[0].cols())
      throw InputError("network training", what + " inputs and targets do not match");
}

}  // namespace

void check_training_sets(const std::vector<Eigen::MatrixXd>& inputs, const std::vector<Eigen::MatrixXd>& targets,
                         const std::vector<Eigen::MatrixXd>& heldout_inputs,
                         const std::vector<Eigen::MatrixXd>& heldout_targets) {
  check_pairs(inputs, targets, "training");
  check_pairs(heldout_inputs, heldout_targets, "held-out");
  if (heldout_inputs[0].cols() != inputs[0].cols() || heldout_targets[0].cols() != targets[0].cols())
    throw InputError("network training", "held-out and training widths differ");
}

}  // namespace talkhead::nn::detail
