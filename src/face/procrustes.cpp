#include "face/procrustes.hpp"

#include <cmath>
#include <stdexcept>

namespace talkhead {

Shape Similarity::apply(const Shape& s) const {
  Shape out(s.rows(), 2);
  out.col(0) = a * s.col(0).array() - b * s.col(1).array() + tx;
  out.col(1) = b * s.col(0).array() + a * s.col(1).array() + ty;
  return out;
}

Eigen::Vector2d Similarity::apply(const Eigen::Vector2d& p) const {
  return {a * p.x() - b * p.y() + tx, b * p.x() + a * p.y() + ty};
}

Similarity Similarity::inverse() const {
  const double d = a * a + b * b;
  const double ia = a / d, ib = -b / d;
  return {ia, ib, -(ia * tx - ib * ty), -(ib * tx + ia * ty)};
}

Similarity Similarity::then(const Similarity& o) const {
  // o(this(p)) = o.R (R p + t) + o.t
  return {o.a * a - o.b * b, o.b * a + o.a * b, o.a * tx - o.b * ty + o.tx, o.b * tx + o.a * ty + o.ty};
}

double Similarity::scale() const { return std::hypot(a, b); }

Similarity mean_similarity(const std::vector<Similarity>& poses, const std::vector<bool>& skip) {
  Similarity m{0, 0, 0, 0};
  double n = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (k < skip.size() && skip[k]) continue;
    m.a += poses[k].a, m.b += poses[k].b, m.tx += poses[k].tx, m.ty += poses[k].ty;
    ++n;
  }
  if (n == 0) return {};
  return {m.a / n, m.b / n, m.tx / n, m.ty / n};
}

Similarity fit_similarity(const Shape& from, const Shape& to) {
  if (from.rows() != to.rows() || from.rows() < 2) throw std::invalid_argument("fit_similarity: shapes differ in size");
  const Eigen::RowVector2d mf = from.colwise().mean(), mt = to.colwise().mean();
  const Shape f = from.rowwise() - mf, t = to.rowwise() - mt;
  const double ff = f.squaredNorm();
  if (!(ff > 0)) throw std::invalid_argument("fit_similarity: degenerate shape");
  // Minimise |sR f + t0 - to|^2 over a = s cos, b = s sin: closed form.
  const double a = (f.col(0).dot(t.col(0)) + f.col(1).dot(t.col(1))) / ff;
  const double b = (f.col(0).dot(t.col(1)) - f.col(1).dot(t.col(0))) / ff;
  Similarity s{a, b, 0, 0};
  Eigen::Vector2d moved = s.apply(Eigen::Vector2d(mf.transpose()));
  s.tx = mt.x() - moved.x();
  s.ty = mt.y() - moved.y();
  return s;
}

namespace {
Shape normalised(const Shape& s) {
  Shape c = s.rowwise() - s.colwise().mean();
  return c / c.norm();
}
}  // namespace

ProcrustesResult generalized_procrustes(const std::vector<Shape>& shapes, int max_iterations, double tolerance) {
  if (shapes.empty()) throw std::invalid_argument("generalized_procrustes: no shapes");
  ProcrustesResult r;
  r.mean = normalised(shapes[0]);  // the first shape fixes the mean's orientation
  for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
    Shape sum = Shape::Zero(r.mean.rows(), 2);
    r.to_mean.clear();
    for (const auto& s : shapes) {
      r.to_mean.push_back(fit_similarity(s, r.mean));
      sum += r.to_mean.back().apply(s);
    }
    // Re-align the new mean to the old one before normalising, so orientation cannot drift.
    Shape next = normalised(sum);
    next = normalised(fit_similarity(next, r.mean).apply(next));
    const double change = (next - r.mean).squaredNorm();
    r.mean = next;
    if (change < tolerance) break;
  }
  r.to_mean.clear();
  for (const auto& s : shapes) r.to_mean.push_back(fit_similarity(s, r.mean));
  return r;
}

}  // namespace talkhead
