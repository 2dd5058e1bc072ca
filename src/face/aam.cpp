#include "face/aam.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace talkhead {
namespace {

Eigen::VectorXd flatten(const Shape& s) {
  Eigen::VectorXd v(2 * s.rows());
  for (Eigen::Index i = 0; i < s.rows(); ++i) v.segment<2>(2 * i) = s.row(i).transpose();
  return v;
}

Shape unflatten(const Eigen::VectorXd& v) {
  Shape s(v.size() / 2, 2);
  for (Eigen::Index i = 0; i < s.rows(); ++i) s.row(i) = v.segment<2>(2 * i).transpose();
  return s;
}

}  // namespace

Eigen::VectorXd AppearanceModel::combine(const Eigen::VectorXd& bs, const Eigen::VectorXd& bg) const {
  Eigen::VectorXd v(bs.size() + bg.size());
  v << shape_weight_ * bs, bg;
  return combined_.project(v);
}

Shape AppearanceModel::shape_of(const Eigen::VectorXd& c) const {
  Eigen::VectorXd v = combined_.reconstruct(c);
  return unflatten(shape_.reconstruct(v.head(shape_.size()) / shape_weight_));
}

Eigen::VectorXd AppearanceModel::texture_of(const Eigen::VectorXd& c) const {
  Eigen::VectorXd v = combined_.reconstruct(c);
  return texture_.reconstruct(v.tail(texture_.size()));
}

Eigen::VectorXd AppearanceModel::residual(const RgbImage& image, const Eigen::VectorXd& c,
                                          const Similarity& pose) const {
  return warp_.sample(image, pose.apply(shape_of(c))) - texture_of(c);
}

Similarity AppearanceModel::perturbed(const Similarity& pose, const Eigen::Vector4d& dt) const {
  // A small similarity in the reference frame, applied before the pose.
  return Similarity{1 + dt[0], dt[1], dt[2], dt[3]}.then(pose);
}

AamFit AppearanceModel::project(const RgbImage& image, const Shape& points) const {
  if (points.rows() != reference_.rows()) throw std::invalid_argument("AppearanceModel::project: wrong point count");
  Similarity to_ref = fit_similarity(points, reference_);
  AamFit f;
  f.pose = to_ref.inverse();
  Eigen::VectorXd bs = shape_.project(flatten(to_ref.apply(points)));
  Eigen::VectorXd bg = texture_.project(warp_.sample(image, points));
  f.c = combine(bs, bg);
  f.shape = f.pose.apply(shape_of(f.c));
  f.texture_rms = -1;  // not evaluated: search() computes it, and projection is its start
  return f;
}

AamFit AppearanceModel::search(const RgbImage& image, const AamFit& start) const {
  AamFit f = start;
  const Eigen::Index k = params();
  const Eigen::VectorXd limit = 3.0 * param_sd();
  Eigen::VectorXd r = residual(image, f.c, f.pose);
  double error = r.squaredNorm();
  f.iterations = 0;
  for (int it = 0; it < options_.search_iterations; ++it) {
    const Eigen::VectorXd dp = -(update_ * r);
    bool improved = false;
    for (double step : {1.0, 0.5, 0.25}) {
      Eigen::VectorXd c = (f.c + step * dp.head(k)).cwiseMax(-limit).cwiseMin(limit);
      Similarity pose = perturbed(f.pose, step * dp.tail<4>());
      Eigen::VectorXd r2 = residual(image, c, pose);
      double e2 = r2.squaredNorm();
      if (e2 < error) {
        f.c = c;
        f.pose = pose;
        r = std::move(r2);
        improved = error - e2 > 1e-6 * error;
        error = e2;
        break;
      }
    }
    ++f.iterations;
    if (!improved) break;
  }
  f.shape = f.pose.apply(shape_of(f.c));
  f.texture_rms = std::sqrt(error / warp_.texture_size());
  return f;
}

double AppearanceModel::psnr(const RgbImage& image, const AamFit& fit) const {
  double mse = fit.texture_rms >= 0 ? fit.texture_rms * fit.texture_rms
                                    : residual(image, fit.c, fit.pose).squaredNorm() / warp_.texture_size();
  return 10.0 * std::log10(255.0 * 255.0 / std::max(mse, 1e-12));
}

void AppearanceModel::render(const Eigen::VectorXd& c, const Similarity& pose, RgbImage& canvas) const {
  warp_.paint(texture_of(c), pose.apply(shape_of(c)), canvas);
}

void AppearanceModel::finish() {
  warp_ = PiecewiseAffineWarp(reference_, triangles_, width_, height_);
}

void AamOptions::validate() const {
  if (!(variance_kept > 0 && variance_kept <= 1)) throw InputError("options", "variance kept must be in (0, 1]");
  // Below 0.1 the reference triangles of a GRID face collapse to under a pixel.
  if (!(texture_scale >= 0.1 && texture_scale <= 4)) throw InputError("options", "texture scale must be in [0.1, 4]");
  if (search_iterations < 0) throw InputError("options", "search iterations must be >= 0");
  if (points.size() < 3) throw InputError("options", "the point set needs at least 3 points");
}

AppearanceModel AppearanceModel::build(const std::vector<RgbImage>& images, const std::vector<Shape>& shapes68,
                                       const AamOptions& options) {
  options.validate();
  if (images.size() != shapes68.size()) throw std::invalid_argument("AppearanceModel::build: images and shapes differ");
  if (images.size() < 3) throw InputError("prototypes", "an appearance model needs at least 3 prototype frames, got " +
                                                            std::to_string(images.size()));
  SerialBlas serial;  // the loops below are parallel; their products are small
  AppearanceModel m;
  m.points_ = options.points;
  m.options_ = options;
  std::vector<Shape> shapes;
  for (const auto& s : shapes68) shapes.push_back(options.points.select(s));
  ProcrustesResult gpa = generalized_procrustes(shapes);

  // Reference frame: the mean shape at the prototypes' mean pixel size, with a 2-pixel margin.
  double size = 0;
  for (const auto& t : gpa.to_mean) size += 1.0 / t.scale();
  size *= options.texture_scale / gpa.to_mean.size();
  Shape scaled = gpa.mean * size;
  Eigen::RowVector2d lo = scaled.colwise().minCoeff();
  Similarity base{size, 0, 2 - lo.x(), 2 - lo.y()};  // mean frame -> reference frame
  m.reference_ = base.apply(gpa.mean);
  m.width_ = static_cast<int>(std::ceil(m.reference_.col(0).maxCoeff())) + 3;
  m.height_ = static_cast<int>(std::ceil(m.reference_.col(1).maxCoeff())) + 3;
  m.triangles_ = delaunay(m.reference_);
  m.finish();

  const auto n = static_cast<Eigen::Index>(shapes.size());
  Eigen::MatrixXd S(n, 2 * m.reference_.rows()), G(n, m.warp_.texture_size());
  std::vector<Similarity> poses(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Similarity to_ref = gpa.to_mean[i].then(base);
    poses[i] = to_ref.inverse();
    S.row(i) = flatten(to_ref.apply(shapes[i])).transpose();
  }
  parallel_for(n, [&](Eigen::Index i) { G.row(i) = m.warp_.sample(images[i], shapes[i]).transpose(); });
  m.shape_ = Pca::fit(S, options.variance_kept);
  m.texture_ = Pca::fit(G, options.variance_kept);
  m.shape_weight_ = std::sqrt(m.texture_.total_variance / m.shape_.total_variance);
  Eigen::MatrixXd B(n, m.shape_.size() + m.texture_.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    B.row(i).head(m.shape_.size()) = m.shape_weight_ * m.shape_.project(S.row(i).transpose()).transpose();
    B.row(i).tail(m.texture_.size()) = m.texture_.project(G.row(i).transpose()).transpose();
  }
  m.combined_ = Pca::fit(B, options.variance_kept);
  std::vector<AamFit> fits(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    fits[i].c = m.combined_.project(B.row(i).transpose());
    fits[i].pose = poses[i];
  }
  m.learn_update_matrix(images, fits);
  return m;
}

void AppearanceModel::learn_update_matrix(const std::vector<RgbImage>& images, const std::vector<AamFit>& fits) {
  const Eigen::Index k = params(), np = k + 4, d = warp_.texture_size();
  // Steps: +-0.25 and +-0.5 standard deviations for c; for the pose, 1% and 2% in scale and
  // rotation and 1 and 2 reference pixels in translation (Cootes et al. 2001, section 4.2).
  step_.resize(np);
  step_.head(k) = 0.25 * param_sd();
  step_.tail<4>() << 0.01, 0.01, 1.0, 1.0;
  std::vector<Eigen::VectorXd> base(fits.size());
  parallel_for(static_cast<Eigen::Index>(fits.size()),
               [&](Eigen::Index i) { base[i] = residual(images[i], fits[i].c, fits[i].pose); });
  // Texture is linear in c: its change for a step h in c_j is h times this column, so only the
  // shape (cheap) and the image sample need recomputing per perturbation.
  const Eigen::MatrixXd texture_jacobian =
      texture_.basis * combined_.basis.bottomRows(texture_.size());  // d x k
  std::vector<Eigen::VectorXd> model_texture(fits.size());
  for (std::size_t i = 0; i < fits.size(); ++i) model_texture[i] = texture_of(fits[i].c);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(d, np);
  // Columns in parallel, prototypes summed in order: the result does not depend on threads.
  parallel_for<Schedule::dynamic>(np, [&](Eigen::Index j) {
    Eigen::VectorXd col = Eigen::VectorXd::Zero(d);
    for (std::size_t i = 0; i < fits.size(); ++i)
      for (double mult : {-2.0, -1.0, 1.0, 2.0}) {
        const double h = mult * step_[j];
        Eigen::VectorXd c = fits[i].c;
        Similarity pose = fits[i].pose;
        if (j < k) {
          c[j] += h;
        } else {
          Eigen::Vector4d dt = Eigen::Vector4d::Zero();
          dt[j - k] = h;
          pose = perturbed(pose, dt);
        }
        Eigen::VectorXd r = warp_.sample(images[i], pose.apply(shape_of(c))) - model_texture[i];
        if (j < k) r -= h * texture_jacobian.col(j);
        col += (r - base[i]) / h;
      }
    J.col(j) = col / (4.0 * fits.size());
  });
  Eigen::MatrixXd JtJ = J.transpose() * J;
  JtJ.diagonal().array() += 1e-9 * JtJ.diagonal().mean();  // guards a mode the texture cannot see
  update_ = JtJ.ldlt().solve(J.transpose());
}

}  // namespace talkhead
