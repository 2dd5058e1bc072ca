// Delaunay triangulation and the piecewise affine warp between a reference shape and any
// other shape with the same points.
//
// Contract: the reference frame is a width x height pixel grid holding the reference shape;
// its texture is the RGB values (0-255, as doubles, 3 per pixel, pixel-major) of the pixels
// whose centres lie inside a triangle. sample() reads those pixels' counterparts in an image
// through each triangle's affine map (bilinear, clamped at the image border); paint() does
// the inverse, writing a texture into the image region covered by a shape's triangles.
#pragma once
#include <array>
#include <vector>

#include "face/landmarks.hpp"

namespace talkhead {

using Triangle = std::array<int, 3>;

// Delaunay triangulation of the points (OpenCV's Subdiv2D); throws std::invalid_argument for
// fewer than 3 distinct points.
std::vector<Triangle> delaunay(const Shape& points);

class PiecewiseAffineWarp {
 public:
  PiecewiseAffineWarp() = default;
  // `reference` must lie inside [0, width) x [0, height).
  PiecewiseAffineWarp(const Shape& reference, std::vector<Triangle> triangles, int width, int height);

  std::size_t pixel_count() const { return pixels_.size(); }
  std::size_t texture_size() const { return 3 * pixels_.size(); }
  int width() const { return width_; }
  int height() const { return height_; }
  const Shape& reference() const { return reference_; }
  const std::vector<Triangle>& triangles() const { return triangles_; }

  Eigen::VectorXd sample(const RgbImage& image, const Shape& shape) const;
  void paint(const Eigen::VectorXd& texture, const Shape& shape, RgbImage& image) const;
  // Reference-frame pixel coordinates of texture entry 3*i..3*i+2.
  Eigen::Vector2i pixel(std::size_t i) const { return {pixels_[i].x, pixels_[i].y}; }

 private:
  struct Pixel {
    int x, y, triangle;
    double w0, w1, w2;  // barycentric weights of the pixel centre in its triangle
  };
  Shape reference_;
  std::vector<Triangle> triangles_;
  int width_ = 0, height_ = 0;
  std::vector<Pixel> pixels_;
  std::vector<int> index_;  // width*height -> pixel index or -1
};

}  // namespace talkhead
