#include "face/warp.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace talkhead {
namespace {

// Barycentric weights of p in triangle (a, b, c); nullopt-like via `ok` for degenerate ones.
bool barycentric(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 const Eigen::Vector2d& c, double& w0, double& w1, double& w2) {
  const double det = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
  if (std::abs(det) < 1e-12) return false;
  w0 = ((b.y() - c.y()) * (p.x() - c.x()) + (c.x() - b.x()) * (p.y() - c.y())) / det;
  w1 = ((c.y() - a.y()) * (p.x() - c.x()) + (a.x() - c.x()) * (p.y() - c.y())) / det;
  w2 = 1 - w0 - w1;
  return true;
}

Eigen::Vector2d point(const Shape& s, int i) { return {s(i, 0), s(i, 1)}; }

// The pixel rows or columns [first, last] of [0, size) that a triangle spanning [lo, hi]
// touches; false when none (or a coordinate is not finite). Clamped in floating point, so a
// far-off shape never overflows an int.
bool pixel_span(double lo, double hi, int size, int& first, int& last) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || hi < 0 || lo > size - 1) return false;
  first = static_cast<int>(std::floor(std::max(lo, 0.0)));
  last = static_cast<int>(std::ceil(std::min(hi, size - 1.0)));
  return true;
}

// Bilinear sample of channel values at (x, y) in pixel-centre coordinates, clamped.
void bilinear(const RgbImage& im, double x, double y, double out[3]) {
  // A NaN coordinate (a wild fit or shape) reads the corner pixel instead of overflowing.
  x = std::isfinite(x) ? std::clamp(x - 0.5, 0.0, im.width - 1.0) : 0.0;
  y = std::isfinite(y) ? std::clamp(y - 0.5, 0.0, im.height - 1.0) : 0.0;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = x - x0, fy = y - y0;
  const auto *p00 = im.pixel(x0, y0), *p10 = im.pixel(x1, y0), *p01 = im.pixel(x0, y1), *p11 = im.pixel(x1, y1);
  for (int c = 0; c < 3; ++c)
    out[c] = (1 - fy) * ((1 - fx) * p00[c] + fx * p10[c]) + fy * ((1 - fx) * p01[c] + fx * p11[c]);
}

}  // namespace

std::vector<Triangle> delaunay(const Shape& points) {
  if (points.rows() < 3) throw std::invalid_argument("delaunay: fewer than 3 points");
  Eigen::Vector2d lo = points.colwise().minCoeff(), hi = points.colwise().maxCoeff();
  const double pad = 1.0 + (hi - lo).maxCoeff();
  cv::Subdiv2D subdiv(cv::Rect(static_cast<int>(std::floor(lo.x() - pad)), static_cast<int>(std::floor(lo.y() - pad)),
                               static_cast<int>(std::ceil(hi.x() - lo.x() + 2 * pad)),
                               static_cast<int>(std::ceil(hi.y() - lo.y() + 2 * pad))));
  std::vector<int> vertex_of_input(points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    vertex_of_input[i] = subdiv.insert(cv::Point2f(static_cast<float>(points(i, 0)), static_cast<float>(points(i, 1))));
  // Subdiv2D numbers its own vertices (4 outer ones first); map back to input indices.
  std::vector<int> input_of_vertex(points.rows() + 8, -1);
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    if (vertex_of_input[i] >= 0 && vertex_of_input[i] < static_cast<int>(input_of_vertex.size()))
      if (input_of_vertex[vertex_of_input[i]] < 0) input_of_vertex[vertex_of_input[i]] = static_cast<int>(i);
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  std::vector<Triangle> out;
  for (const auto& t : list) {
    Triangle tri{};
    bool inner = true;
    for (int k = 0; k < 3 && inner; ++k) {
      int v = subdiv.findNearest(cv::Point2f(t[2 * k], t[2 * k + 1]));
      inner = v >= 0 && v < static_cast<int>(input_of_vertex.size()) && input_of_vertex[v] >= 0;
      if (inner) tri[k] = input_of_vertex[v];
    }
    if (!inner) continue;  // touches Subdiv2D's outer bounding vertices
    std::sort(tri.begin(), tri.end());
    out.push_back(tri);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) throw std::invalid_argument("delaunay: points are collinear");
  return out;
}

PiecewiseAffineWarp::PiecewiseAffineWarp(const Shape& reference, std::vector<Triangle> triangles, int width,
                                         int height)
    : reference_(reference), triangles_(std::move(triangles)), width_(width), height_(height),
      index_(static_cast<std::size_t>(width) * height, -1) {
  for (int t = 0; t < static_cast<int>(triangles_.size()); ++t) {
    const auto& tri = triangles_[t];
    Eigen::Vector2d a = point(reference_, tri[0]), b = point(reference_, tri[1]), c = point(reference_, tri[2]);
    int x0, x1, y0, y1;
    if (!pixel_span(std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}), width_, x0, x1) ||
        !pixel_span(std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()}), height_, y0, y1))
      continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        double w0, w1, w2;
        if (index_[y * width_ + x] >= 0) continue;  // shared edge: first triangle keeps it
        if (!barycentric({x + 0.5, y + 0.5}, a, b, c, w0, w1, w2)) continue;
        if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
        index_[y * width_ + x] = static_cast<int>(pixels_.size());
        pixels_.push_back({x, y, t, w0, w1, w2});
      }
  }
  // Row-major order makes sample() stream through memory.
  std::sort(pixels_.begin(), pixels_.end(), [](const Pixel& p, const Pixel& q) {
    return p.y != q.y ? p.y < q.y : p.x < q.x;
  });
  std::fill(index_.begin(), index_.end(), -1);
  for (std::size_t i = 0; i < pixels_.size(); ++i) index_[pixels_[i].y * width_ + pixels_[i].x] = static_cast<int>(i);
}

Eigen::VectorXd PiecewiseAffineWarp::sample(const RgbImage& image, const Shape& shape) const {
  Eigen::VectorXd g(texture_size());
  for (std::size_t i = 0; i < pixels_.size(); ++i) {
    const auto& p = pixels_[i];
    const auto& tri = triangles_[p.triangle];
    const double x = p.w0 * shape(tri[0], 0) + p.w1 * shape(tri[1], 0) + p.w2 * shape(tri[2], 0);
    const double y = p.w0 * shape(tri[0], 1) + p.w1 * shape(tri[1], 1) + p.w2 * shape(tri[2], 1);
    bilinear(image, x, y, &g[3 * i]);
  }
  return g;
}

void PiecewiseAffineWarp::paint(const Eigen::VectorXd& texture, const Shape& shape, RgbImage& image) const {
  // The texture as an image of the reference frame, grown by two pixels so that bilinear
  // reads at the hull's edge see texture, not black.
  RgbImage ref{width_, height_, std::vector<std::uint8_t>(static_cast<std::size_t>(width_) * height_ * 3, 0)};
  std::vector<char> known(static_cast<std::size_t>(width_) * height_, 0);
  for (std::size_t i = 0; i < pixels_.size(); ++i) {
    auto* q = ref.pixel(pixels_[i].x, pixels_[i].y);
    for (int c = 0; c < 3; ++c) q[c] = static_cast<std::uint8_t>(std::clamp(std::lround(texture[3 * i + c]), 0L, 255L));
    known[pixels_[i].y * width_ + pixels_[i].x] = 1;
  }
  for (int pass = 0; pass < 2; ++pass) {
    auto grown = known;
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        if (known[y * width_ + x]) continue;
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_ || !known[ny * width_ + nx]) continue;
          std::copy_n(ref.pixel(nx, ny), 3, ref.pixel(x, y));
          grown[y * width_ + x] = 1;
          break;
        }
      }
    known.swap(grown);
  }
  for (const auto& tri : triangles_) {
    Eigen::Vector2d a = point(shape, tri[0]), b = point(shape, tri[1]), c = point(shape, tri[2]);
    Eigen::Vector2d ra = point(reference_, tri[0]), rb = point(reference_, tri[1]), rc = point(reference_, tri[2]);
    int x0, x1, y0, y1;
    if (!pixel_span(std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}), image.width, x0, x1) ||
        !pixel_span(std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()}), image.height, y0, y1))
      continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        double w0, w1, w2;
        if (!barycentric({x + 0.5, y + 0.5}, a, b, c, w0, w1, w2)) continue;
        if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
        Eigen::Vector2d r = w0 * ra + w1 * rb + w2 * rc;
        double v[3];
        bilinear(ref, r.x(), r.y(), v);
        auto* q = image.pixel(x, y);
        for (int k = 0; k < 3; ++k) q[k] = static_cast<std::uint8_t>(std::clamp(std::lround(v[k]), 0L, 255L));
      }
  }
}

}  // namespace talkhead
