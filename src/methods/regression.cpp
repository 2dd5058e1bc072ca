#include "methods/regression.hpp"

#include <Eigen/Cholesky>
#include <limits>

#include "audio/features.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "metrics/metrics.hpp"

namespace talkhead {
namespace {

Eigen::MatrixXd stack(const std::vector<Eigen::MatrixXd>& parts) {
  Eigen::Index rows = 0;
  for (const auto& p : parts) rows += p.rows();
  Eigen::MatrixXd out(rows, parts.empty() ? 0 : parts[0].cols());
  Eigen::Index r = 0;
  for (const auto& p : parts) {
    out.middleRows(r, p.rows()) = p;
    r += p.rows();
  }
  return out;
}

Eigen::MatrixXd apply(const Eigen::MatrixXd& W, const Eigen::MatrixXd& X) {
  if (W.rows() != X.cols() + 1) throw InputError("regression", "input width does not match the model");
  return (X * W.bottomRows(W.rows() - 1)).rowwise() + W.row(0);
}

class MeanFace : public Method {
 public:
  explicit MeanFace(Eigen::RowVectorXd mean) : mean_(std::move(mean)) {}
  std::string name() const override { return "mean-face"; }
  std::string settings() const override { return "-"; }
  bool fits(Eigen::Index, Eigen::Index params) const override { return mean_.size() == params; }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>&,
                          const SynthesisOptions&) const override {
    return mean_.replicate(audio.rows(), 1);
  }
  int context_frames() const override { return 0; }
  void write(BinaryWriter& w) const override {
    w.put_string(name());
    w.put_matrix(mean_);
  }

 private:
  Eigen::RowVectorXd mean_;
};

// A ridge regressor over windows of per-frame inputs; the subclass turns a sentence into its
// per-frame input rows.
class WindowRegression : public Method {
 public:
  WindowRegression(std::string name, std::vector<std::string> alphabet, int k, double lambda, Eigen::MatrixXd W)
      : name_(std::move(name)), alphabet_(std::move(alphabet)), k_(k), lambda_(lambda), W_(std::move(W)) {}
  std::string name() const override { return name_; }
  std::string settings() const override { return "k=" + std::to_string(k_) + " lambda=" + std::to_string(lambda_); }
  bool fits(Eigen::Index audio_dims, Eigen::Index params) const override {
    const Eigen::Index D = uses_phones() ? static_cast<Eigen::Index>(alphabet_.size()) + 1 : audio_dims;
    return W_.cols() == params && W_.rows() == D * (2 * k_ + 1) + 1;
  }
  Eigen::MatrixXd predict(const Eigen::MatrixXd& audio, const std::vector<std::string>& phones,
                          const SynthesisOptions&) const override {
    return apply(W_, stack_context(frame_inputs(audio, phones, alphabet_, uses_phones()), k_));
  }
  int context_frames() const override { return k_; }
  void write(BinaryWriter& w) const override {
    w.put_string(name_);
    write_alphabet(w, alphabet_);
    w.put<std::int32_t>(k_);
    w.put<double>(lambda_);
    w.put_matrix(W_);
  }
  bool uses_phones() const { return name_ == "phone-regression"; }

 private:
  std::string name_;
  std::vector<std::string> alphabet_;
  int k_;
  double lambda_;
  Eigen::MatrixXd W_;
};

}  // namespace

MethodPtr train_regression(const std::string& name, const MethodTrainingData& train,
                           const MethodTrainingData& validation) {
  const bool one_hot = name == "phone-regression";
  const std::vector<std::string> alphabet = one_hot ? phone_alphabet(train) : std::vector<std::string>{};
  auto design = [&](const MethodTrainingData& d, int k) {
    std::vector<Eigen::MatrixXd> rows;
    for (std::size_t i = 0; i < d.audio.size(); ++i)
      rows.push_back(stack_context(frame_inputs(d.audio[i], d.phones[i], alphabet, one_hot), k));
    return stack(rows);
  };
  const Eigen::MatrixXd Z = stack(train.visual);
  if (validation.audio.empty()) {
    constexpr int k = 3;
    constexpr double lambda = 10;
    return std::make_shared<WindowRegression>(name, alphabet, k, lambda, ridge(design(train, k), Z, lambda));
  }
  // The refit on the training sentences is the grid's own solution: each k's products are
  // formed once and solved for every lambda.
  const Eigen::MatrixXd Zv = stack(validation.visual);
  int best_k = 0;
  double best_lambda = 0, best = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd best_W;
  for (int k : {0, 1, 2, 3, 4, 6, 8, 10, 12}) {
    const RidgeProblem problem(design(train, k), Z);
    const Eigen::MatrixXd Xv = design(validation, k);
    for (double lambda : {0.01, 0.1, 1.0, 10.0, 100.0, 1000.0, 1e4, 1e5}) {
      Eigen::MatrixXd W = problem.solve(lambda);
      const double e = mse(apply(W, Xv), Zv);
      if (e < best) {
        best = e;
        best_k = k;
        best_lambda = lambda;
        best_W = std::move(W);
      }
    }
  }
  return std::make_shared<WindowRegression>(name, alphabet, best_k, best_lambda, std::move(best_W));
}

RidgeProblem::RidgeProblem(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Z) {
  if (X.rows() != Z.rows() || X.rows() == 0) throw std::invalid_argument("ridge: inputs and targets differ");
  // Centre to leave the intercept unpenalised; solve (Xc'Xc + lambda I) W = Xc'Zc. Serial
  // BLAS (the large products go through transpose_product): the result must not depend on
  // the BLAS thread count.
  SerialBlas serial;
  mx_ = X.colwise().mean();
  mz_ = Z.colwise().mean();
  const Eigen::MatrixXd Xc = X.rowwise() - mx_, Zc = Z.rowwise() - mz_;
  gram_ = transpose_product(Xc, Xc);
  cross_ = transpose_product(Xc, Zc);
}

Eigen::MatrixXd RidgeProblem::solve(double lambda) const {
  Eigen::MatrixXd A = gram_;
  A.diagonal().array() += lambda;
  const Eigen::MatrixXd Wx = A.ldlt().solve(cross_);
  Eigen::MatrixXd W(gram_.cols() + 1, cross_.cols());
  W.row(0) = mz_ - mx_ * Wx;
  W.bottomRows(gram_.cols()) = Wx;
  return W;
}

Eigen::MatrixXd ridge(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Z, double lambda) {
  return RidgeProblem(X, Z).solve(lambda);
}

MethodPtr train_mean_face(const MethodTrainingData& train) {
  return std::make_shared<MeanFace>(stack(train.visual).colwise().mean());
}

MethodPtr read_mean_face(BinaryReader& r) {
  Eigen::RowVectorXd mean;
  r.matrix_into(mean);
  return std::make_shared<MeanFace>(std::move(mean));
}

MethodPtr read_regression(const std::string& name, BinaryReader& r) {
  std::vector<std::string> alphabet = read_alphabet(r);
  int k = r.get<std::int32_t>();
  double lambda = r.real();
  Eigen::MatrixXd W = r.matrix();
  if (k < 0 || k > 100) r.fail("has a bad regression window");
  return std::make_shared<WindowRegression>(name, std::move(alphabet), k, lambda, std::move(W));
}

}  // namespace talkhead
