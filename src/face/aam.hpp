// Active Appearance Model (Cootes, Edwards and Taylor 2001) as section 3.2 of the paper:
// Procrustes-aligned shapes, Delaunay triangulation of the mean shape, textures warped to it
// by the piecewise affine warp, PCA of shape and of texture, then PCA of the concatenated,
// variance-weighted parameters; each PCA keeps `variance_kept` of its variance.
//
// Contract: "combined parameters" c are the model's output per frame. A frame's fit also
// has a pose, the similarity from the model's reference frame to the image; shape_of(c) is in
// the reference frame. search() is the AAM search of Cootes et al. (2001) with a fixed
// gradient matrix: the derivative of the texture residual with respect to c and the pose,
// estimated once at build time by numeric differentiation over the prototypes, gives the
// update dp = -R r; steps of 1, 0.5 and 0.25 are tried and the first that lowers the residual
// is taken. An AppearanceModel is immutable after build and safe to share across threads.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "face/landmarks.hpp"
#include "face/pca.hpp"
#include "face/procrustes.hpp"
#include "face/warp.hpp"

namespace talkhead {

struct AamOptions {
  PointSet points = PointSet::lower_face();
  double variance_kept = 0.99;   // for shape, texture and combined PCA alike
  // Reference frame size relative to the prototypes' mean face size. 0.7 halves the texture
  // (3.8k instead of 8k pixels on GRID) for faster fitting at equal PSNR (docs/methods.md).
  double texture_scale = 0.7;
  int search_iterations = 10;
  // Throws InputError("options", ...) unless variance_kept is in (0, 1], texture_scale in
  // [0.1, 4], search_iterations >= 0 and the point set has at least 3 points.
  void validate() const;
};

struct AamFit {
  Eigen::VectorXd c;        // combined parameters
  Similarity pose;          // reference frame -> image
  Shape shape;              // fitted points in image pixels (the model's point set)
  double texture_rms = -1;  // RMS of the texture residual in grey levels; -1 = not evaluated
  int iterations = 0;
};

class AppearanceModel {
 public:
  // images[i] with its 68-point markup shapes68[i]; at least 3 prototypes.
  static AppearanceModel build(const std::vector<RgbImage>& images, const std::vector<Shape>& shapes68,
                               const AamOptions& options);

  Eigen::Index params() const { return combined_.size(); }
  Eigen::Index shape_modes() const { return shape_.size(); }
  Eigen::Index texture_modes() const { return texture_.size(); }
  const PointSet& points() const { return points_; }
  const PiecewiseAffineWarp& warp() const { return warp_; }
  // Standard deviation of each combined parameter over the prototypes.
  Eigen::VectorXd param_sd() const { return combined_.variances.cwiseSqrt(); }

  Shape shape_of(const Eigen::VectorXd& c) const;          // reference frame
  Eigen::VectorXd texture_of(const Eigen::VectorXd& c) const;

  // Parameters of a frame whose points are known (image pixels, model point set): pose by
  // Procrustes, shape and texture projected.
  AamFit project(const RgbImage& image, const Shape& points) const;
  AamFit search(const RgbImage& image, const AamFit& start) const;
  // Reconstruction PSNR (dB) of a fit over the face's pixels in the reference frame (from
  // fit.texture_rms when the fit carries it).
  double psnr(const RgbImage& image, const AamFit& fit) const;
  // Paints the face of parameters c at `pose` into `canvas`.
  void render(const Eigen::VectorXd& c, const Similarity& pose, RgbImage& canvas) const;

  void write(std::string& out) const;
  // `verified`: the bytes were checked by an enclosing record's checksum (read_record).
  static AppearanceModel read(std::string_view in, std::size_t& pos, const std::string& origin,
                              bool verified = false);
  void save(const std::filesystem::path& path) const;
  static AppearanceModel load(const std::filesystem::path& path);

 private:
  Eigen::VectorXd residual(const RgbImage& image, const Eigen::VectorXd& c, const Similarity& pose) const;
  Eigen::VectorXd combine(const Eigen::VectorXd& bs, const Eigen::VectorXd& bg) const;
  Similarity perturbed(const Similarity& pose, const Eigen::Vector4d& dt) const;
  void learn_update_matrix(const std::vector<RgbImage>& images, const std::vector<AamFit>& fits);
  void finish();  // derived state after build or read

  PointSet points_;
  AamOptions options_;
  Pca shape_, texture_, combined_;
  double shape_weight_ = 1;   // W_s = r I, r^2 = texture variance / shape variance
  Shape reference_;           // mean shape in reference-frame pixels
  std::vector<Triangle> triangles_;
  int width_ = 0, height_ = 0;
  Eigen::MatrixXd update_;    // (params + 4) x texture size: dp = -update_ * r
  Eigen::VectorXd step_;      // finite-difference step per parameter (for diagnostics)
  PiecewiseAffineWarp warp_;
};

}  // namespace talkhead
