// Shared Gaussian process dynamical model (SGPDM), section 2.1.1 of the SSGPDM-VLMM paper:
// audio Y (N x D_Y) and visual Z (N x D_Z) generated from one latent X (N x d) by GPs with
// RBF kernels, and GP autoregressive dynamics on X over several sequences.
//
// Requires of train(): Y and Z with the same rows, finite; sequence lengths >= 1 summing to
// the rows. Guarantees: the trained model's latent points, hyperparameters and predictors
// are finite, or InputError is thrown naming `origin`.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gp/back_constraint.hpp"
#include "gp/objective.hpp"
#include "gp/optimise.hpp"
#include "gp/predictor.hpp"

namespace talkhead::gp {

enum class LatentInit { pca, cca };

struct SgpdmOptions {
  int latent_dim = 6;
  bool dynamics = true;
  double dynamics_snr = 100.0;   // signal : noise variance of the dynamics GP (paper: 100:1)
  double dynamics_inv_width = 1.0;
  double dynamics_linear = 0.0;  // > 0 adds a linear kernel of this variance to the dynamics
  double first_point_var = 1.0;
  // > 0: when the data has more frames than this, the GPs are sparse with this many inducing
  // points (Titsias 2009, sparse_objective.hpp), O(N M^2) instead of O(N^3). 0: exact, as the paper.
  int inducing = 0;
  // Back-constraints (eq. 8): X a kernel regression of the audio, learnt as its weights;
  // synthesis starts at the audio's mapped latent point. Exact models only.
  bool back_constraints = false;
  LatentInit init = LatentInit::pca;
  Optimiser optimiser = Optimiser::lbfgs;
  OptimiseOptions optimise{200, 1e-6, 1e-8};
  // Inference (point and sequence optimisation of latent points for new audio).
  OptimiseOptions inference{10, 1e-6, 1e-8};  // 50, 20, 10 gave equal validation ACC (docs/methods.md)
  // Throws InputError("options", ...) unless latent_dim is in 1..64, the variances and the
  // width are positive and finite, the iteration counts and `inducing` are >= 0, and a sparse
  // model has no linear dynamics kernel.
  void validate() const;
};

struct TrainReport {
  double initial_objective = 0, final_objective = 0;
  OptimiseResult optimiser;
  int jitter_events = 0;
};

// A visual vector to be explained at one latent point of an inference problem (the
// smoothness term across state switches, section 4.2.3).
struct VisualConstraint {
  Eigen::VectorXd z;  // in the visual data's original units
  int at = 0;         // index of the latent point it constrains
};

class Sgpdm {
 public:
  static Sgpdm train(const Matrix& Y, const Matrix& Z, const std::vector<int>& lengths, const SgpdmOptions& options,
                     const std::string& origin, TrainReport* report = nullptr);

  int latent_dim() const { return static_cast<int>(X_.cols()); }
  Eigen::Index size() const { return X_.rows(); }
  const Matrix& latent() const { return X_; }
  // The inducing points of a sparse model (M x d); empty for an exact one.
  const Matrix& inducing() const { return U_; }
  const ObsParams& audio_params() const { return py_; }
  const ObsParams& visual_params() const { return pz_; }
  const SgpdmOptions& options() const { return options_; }
  const std::vector<int>& lengths() const { return lengths_; }
  // Visual training vector i (0 <= i < size()), in its original units.
  Eigen::RowVectorXd visual_vector(Eigen::Index i) const { return Z_.row(i) + z_mean_; }

  // Training latent point whose audio is nearest to y (scaled space), for initialisation.
  Eigen::VectorXd nearest_latent(const Eigen::VectorXd& y) const;
  // Where inference starts for audio y: the back-constraint's latent point of y when the
  // model has one, else nearest_latent(y).
  Eigen::VectorXd start_latent(const Eigen::VectorXd& y) const;
  const BackConstraint& back_constraint() const { return back_; }
  // -log p(y | x) and -log p(z | x) under the observation GPs (constant dropped); add gradients.
  double audio_nll(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Eigen::VectorXd* gx) const;
  double visual_nll(const Eigen::VectorXd& x, const Eigen::VectorXd& z, Eigen::VectorXd* gx) const;
  // -log N(x; mu, Sigma) of eq. (12), the prior on the first latent point of a run after a
  // switch: mu and the diagonal Sigma are the mean and variance of this model's training
  // sequences' first points (the variance floored at a tenth of the latent points' own, so a
  // state with few sequences does not pin its runs to one point); adds its gradient.
  double first_point_nll(const Eigen::VectorXd& x, Eigen::VectorXd* gx) const;
  // -log p(x_next | x_prev) under the dynamics GP; adds gradients for both points.
  double dynamics_nll(const Eigen::VectorXd& prev, const Eigen::VectorXd& next, Eigen::VectorXd* gprev,
                      Eigen::VectorXd* gnext) const;

  // Point optimisation: argmax_x p(y | x) [ * p(c.z | x) ] [ * eq. (12)'s p(x) when
  // `first_prior` ], started at x0. `iterations` > 0 overrides options().inference.max_iterations.
  Eigen::VectorXd optimise_point(const Eigen::VectorXd& y, const Eigen::VectorXd& x0,
                                 const VisualConstraint* c = nullptr, int iterations = 0,
                                 bool first_prior = false) const;
  // Sequence optimisation: argmax over x_1..x_T of prod p(y_t | x_t) prod p(x_t | x_t-1)
  // [ * p(c.z | x_c.at) ] [ * eq. (12)'s p(x_1) when `first_prior` ], rows of Y are audio
  // frames, rows of X0 the start.
  Matrix optimise_sequence(const Matrix& Y, const Matrix& X0, const VisualConstraint* c = nullptr,
                           int iterations = 0, bool first_prior = false) const;

  // Eq. (14): visual mean prediction at x, in the original units.
  Eigen::VectorXd predict_visual(const Eigen::VectorXd& x) const;
  // The dynamics mean: the next latent point after x (x itself when dynamics are off).
  Eigen::VectorXd predict_next(const Eigen::VectorXd& x) const;

  // Versioned, checksummed binary persistence.
  void write(std::string& out) const;
  // `verified`: the bytes were checked by an enclosing record's checksum (read_record).
  static Sgpdm read(std::string_view in, std::size_t& pos, const std::string& origin, bool verified = false);
  void save(const std::filesystem::path& path) const;
  static Sgpdm load(const std::filesystem::path& path);

 private:
  // A predictor as stored (persist.cpp): K^-1 (or a sparse model's variance matrix) and K^-1 T.
  struct PredictorParts {
    Matrix variance, weights;
  };
  void build_predictors();
  // Installs stored predictors; std::invalid_argument("has ...") when their sizes do not fit
  // the model's data or its dynamics.
  void adopt_predictors(PredictorParts audio, PredictorParts visual, std::optional<PredictorParts> dynamics);
  Matrix dynamics_targets(Matrix* inputs) const;
  void build_data_views();
  void build_first_point_prior();
  SgpdmOptions options_;
  std::vector<int> lengths_;
  Matrix Y_, Z_;                    // centred data
  Matrix Y_scaled_;                 // Y_ times the audio scaling W (nearest_latent's space)
  Eigen::RowVectorXd y_mean_, z_mean_;
  Matrix X_;
  Matrix U_;  // inducing points (sparse models only)
  BackConstraint back_;
  ObsParams py_, pz_;
  DynamicsParams dyn_;
  GpPredictor audio_, visual_;
  std::optional<GpPredictor> dynamics_;
  Eigen::VectorXd first_mean_, first_inv_var_;  // eq. (12), from X_ and lengths_
};

// Initial latent space: PCA of Y and of Z to d dimensions each (unit variance per
// dimension), averaged (the paper's choice); or CCA's first d canonical variates.
Matrix initial_latent(const Matrix& Y, const Matrix& Z, int d, LatentInit how);

}  // namespace talkhead::gp
