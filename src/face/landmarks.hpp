// Automatic facial markup: dlib's HOG frontal face detector and 68-point shape predictor
// (Kazemi and Sullivan 2014, trained on iBUG 300-W), and .pts landmark files.
//
// Contract: shapes are n x 2 matrices of pixel coordinates (x right, y down), one row per
// point. A Landmarks68 always has 68 rows in dlib/iBUG numbering (0-16 jaw, 17-26 brows,
// 27-35 nose, 36-47 eyes, 48-67 lips). A LandmarkDetector is not thread-safe (dlib's
// detector keeps scratch state): use one per thread; they share the predictor model.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "media/media.hpp"

namespace talkhead {

using Shape = Eigen::Matrix<double, Eigen::Dynamic, 2>;

// Which of the 68 points the appearance model uses. The default is the paper's markup of
// face outline, nose and lips (here 17 + 9 + 20 = 46 points); eyes and brows move with
// blinks and expressions rather than speech.
struct PointSet {
  std::vector<int> indices;  // into the 68-point scheme, increasing
  static PointSet lower_face();
  static PointSet all68();
  // "lower-face", "all", or a comma-separated list of indices and ranges ("0-16,27-35,48-67").
  static PointSet parse(const std::string& spec);
  Shape select(const Shape& landmarks68) const;
  std::size_t size() const { return indices.size(); }
};

class LandmarkDetector {
 public:
  // model: dlib's shape_predictor_68_face_landmarks.dat; empty = default_model().
  explicit LandmarkDetector(const std::filesystem::path& model = {});
  ~LandmarkDetector();
  LandmarkDetector(LandmarkDetector&&) noexcept;

  // $TALKHEAD_DLIB_MODEL, else the file from Debian's libdlib-data.
  static std::filesystem::path default_model();

  // Detects the largest face and returns its 68 points, or nothing if no face is found.
  std::optional<Shape> detect(const RgbImage& image);
  // The 68 points predicted inside the box around `previous` (a tracked face): no detection.
  Shape track(const RgbImage& image, const Shape& previous) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ibug/300-W .pts files: "version: 1", "n_points: N", "{", N lines "x y", "}".
// Coordinates are written as stored (the 300-W files count pixels from 1; talkhead writes and
// reads them unchanged, so a round trip is exact).
Shape read_pts(const std::filesystem::path& path);
void write_pts(const std::filesystem::path& path, const Shape& shape);

}  // namespace talkhead
