// Appearance model file: one binary record (core/binary.hpp), magic "THAAM\0\0\0", version 2
// (1: the same payload with an FNV-1a checksum).
// Payload: point indices, options, the three PCAs (mean, basis, variances, total), shape
// weight, reference shape, triangles, reference frame size, update matrix.
#include "core/atomic_file.hpp"
#include "core/binary.hpp"
#include "core/error.hpp"
#include "face/aam.hpp"

namespace talkhead {
namespace {

constexpr char kMagic[8] = {'T', 'H', 'A', 'A', 'M', '\0', '\0', '\0'};
constexpr std::uint32_t kVersion = 2;

void put_pca(BinaryWriter& w, const Pca& p) {
  w.put_matrix(p.mean);
  w.put_matrix(p.basis);
  w.put_matrix(p.variances);
  w.put<double>(p.total_variance);
}

Pca get_pca(BinaryReader& r) {
  Pca p;
  r.matrix_into(p.mean);
  r.matrix_into(p.basis);
  r.matrix_into(p.variances);
  p.total_variance = r.real();
  if (p.mean.size() != p.basis.rows() || p.variances.size() != p.basis.cols() || !(p.total_variance > 0))
    r.fail("has an inconsistent PCA");
  return p;
}

}  // namespace

void AppearanceModel::write(std::string& out) const {
  BinaryWriter w;
  w.put<std::uint64_t>(points_.indices.size());
  for (int i : points_.indices) w.put<std::int32_t>(i);
  w.put<double>(options_.variance_kept);
  w.put<double>(options_.texture_scale);
  w.put<std::int32_t>(options_.search_iterations);
  put_pca(w, shape_);
  put_pca(w, texture_);
  put_pca(w, combined_);
  w.put<double>(shape_weight_);
  w.put_matrix(reference_);
  w.put<std::uint64_t>(triangles_.size());
  for (const auto& t : triangles_)
    for (int v : t) w.put<std::int32_t>(v);
  w.put<std::int32_t>(width_);
  w.put<std::int32_t>(height_);
  w.put_matrix(update_);
  w.put_matrix(step_);
  write_record(out, kMagic, kVersion, w.bytes());
}

AppearanceModel AppearanceModel::read(std::string_view in, std::size_t& pos, const std::string& origin, bool verified) {
  BinaryReader r = read_record(in, pos, kMagic, kVersion, origin, "appearance model", verified);
  AppearanceModel m;
  auto npoints = r.count(68);
  for (std::uint64_t i = 0; i < npoints; ++i) {
    int v = r.get<std::int32_t>();
    if (v < 0 || v > 67 || (i && v <= m.points_.indices.back())) r.fail("has bad point indices");
    m.points_.indices.push_back(v);
  }
  m.options_.points = m.points_;
  m.options_.variance_kept = r.real();
  m.options_.texture_scale = r.real();
  m.options_.search_iterations = r.get<std::int32_t>();
  m.shape_ = get_pca(r);
  m.texture_ = get_pca(r);
  m.combined_ = get_pca(r);
  m.shape_weight_ = r.real();
  r.matrix_into(m.reference_);
  // A triangulation of n points has at most 2n - 5 triangles.
  auto ntri = r.count(2 * npoints);
  for (std::uint64_t t = 0; t < ntri; ++t) {
    Triangle tri{};
    for (int& v : tri) {
      v = r.get<std::int32_t>();
      if (v < 0 || v >= static_cast<int>(npoints)) r.fail("has a triangle outside the point set");
    }
    m.triangles_.push_back(tri);
  }
  m.width_ = r.get<std::int32_t>();
  m.height_ = r.get<std::int32_t>();
  r.matrix_into(m.update_);
  r.matrix_into(m.step_);
  if (!r.at_end()) r.fail("has bytes after its last field");
  const auto k = m.combined_.size();
  if (m.reference_.rows() != static_cast<Eigen::Index>(npoints) || m.reference_.cols() != 2 ||
      m.shape_.mean.size() != 2 * m.reference_.rows() || m.width_ < 3 || m.height_ < 3 || m.width_ > 4096 ||
      m.height_ > 4096 || m.combined_.mean.size() != m.shape_.size() + m.texture_.size() ||
      m.update_.rows() != k + 4 || m.step_.size() != k + 4 || m.options_.search_iterations < 0 ||
      m.options_.search_iterations > 1000 ||
      !(m.shape_weight_ > 0) || m.reference_.minCoeff() < 0 || m.reference_.col(0).maxCoeff() >= m.width_ ||
      m.reference_.col(1).maxCoeff() >= m.height_)
    r.fail("has inconsistent dimensions");
  // The warp's tables cost O(width * height) per triangle's bounding box: bound the frame by the
  // stored texture's pixels, so that a few bytes cannot ask for millions of pixels.
  if (static_cast<double>(m.width_) * m.height_ > 64.0 * (m.texture_.mean.size() / 3.0) + 4096)
    r.fail("has a reference frame far larger than its texture");
  m.finish();
  if (m.warp_.texture_size() != static_cast<std::size_t>(m.texture_.mean.size()) ||
      m.update_.cols() != m.texture_.mean.size())
    r.fail("has a texture size that does not match its reference frame");
  return m;
}

void AppearanceModel::save(const std::filesystem::path& path) const {
  std::string out;
  write(out);
  write_file_atomic(path, out);
}

AppearanceModel AppearanceModel::load(const std::filesystem::path& path) {
  std::string in = read_file(path);
  std::size_t pos = 0;
  return read(in, pos, path.string());
}

}  // namespace talkhead
