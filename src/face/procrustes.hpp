// Similarity transforms and generalised Procrustes alignment of 2-D shapes.
//
// Contract: shapes are n x 2 (see landmarks.hpp) with n >= 2 and the same n throughout.
// fit_similarity is the least-squares similarity (Umeyama 1991, without reflection);
// generalized_procrustes returns a mean of unit size centred at the origin, each shape's
// transform onto it, and converges or stops after max_iterations.
#pragma once
#include <vector>

#include "face/landmarks.hpp"

namespace talkhead {

// x' = a x - b y + tx,  y' = b x + a y + ty  (scale sqrt(a^2+b^2), angle atan2(b, a)).
struct Similarity {
  double a = 1.0, b = 0.0, tx = 0.0, ty = 0.0;
  Shape apply(const Shape& s) const;
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
  Similarity inverse() const;
  Similarity then(const Similarity& outer) const;  // outer o this
  double scale() const;
};

Similarity fit_similarity(const Shape& from, const Shape& to);

// The mean of the poses whose `skip` entry is false (all when skip is empty): a, b, tx and ty
// averaged, which for the small rotations of a head is the pose between them. The identity
// when every pose is skipped.
Similarity mean_similarity(const std::vector<Similarity>& poses, const std::vector<bool>& skip = {});

struct ProcrustesResult {
  Shape mean;                       // centred, Frobenius norm 1
  std::vector<Similarity> to_mean;  // shape i -> mean frame
  int iterations = 0;
};

ProcrustesResult generalized_procrustes(const std::vector<Shape>& shapes, int max_iterations = 100,
                                        double tolerance = 1e-12);

}  // namespace talkhead
