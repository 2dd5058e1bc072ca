#include "render/render.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"

namespace talkhead {

std::vector<RgbImage> render_faces(const AppearanceModel& aam, const Eigen::MatrixXd& params,
                                   const std::vector<Similarity>& poses, const RgbImage& background) {
  if (poses.size() != 1 && poses.size() != static_cast<std::size_t>(params.rows()))
    throw std::invalid_argument("render_faces: one pose per frame, or one for all");
  std::vector<RgbImage> out(params.rows(), background);
  parallel_for(params.rows(), [&](Eigen::Index k) {
    aam.render(params.row(k).transpose(), poses.size() == 1 ? poses[0] : poses[k], out[k]);
  });
  return out;
}

RgbImage side_by_side(const RgbImage& left, const RgbImage& right) {
  if (left.height != right.height) throw std::invalid_argument("side_by_side: heights differ");
  RgbImage out{left.width + right.width, left.height,
               std::vector<std::uint8_t>(static_cast<std::size_t>(left.width + right.width) * left.height * 3)};
  for (int y = 0; y < out.height; ++y) {
    std::copy_n(left.pixel(0, y), left.width * 3, out.pixel(0, y));
    std::copy_n(right.pixel(0, y), right.width * 3, out.pixel(left.width, y));
  }
  return out;
}

void write_png(const std::filesystem::path& path, const RgbImage& image) {
  write_file_atomic(path, encode_png(image));
}

RgbImage plot_series(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, int columns, const std::string& name_a,
                     const std::string& name_b) {
  columns = std::min<int>(columns, static_cast<int>(a.cols()));
  const int panel_h = 140, width = 900, left = 60, right = 20, top = 30;
  cv::Mat img(top + columns * panel_h + 10, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int n = static_cast<int>(a.rows());
  for (int c = 0; c < columns; ++c) {
    double lo = a.col(c).minCoeff(), hi = a.col(c).maxCoeff();
    if (b.size()) {
      lo = std::min(lo, b.col(c).minCoeff());
      hi = std::max(hi, b.col(c).maxCoeff());
    }
    if (hi - lo < 1e-12) hi = lo + 1;
    const int y0 = top + c * panel_h;
    auto px = [&](int k) { return left + (width - left - right) * k / std::max(1, n - 1); };
    auto py = [&](double v) { return y0 + 10 + static_cast<int>((panel_h - 30) * (hi - v) / (hi - lo)); };
    cv::rectangle(img, {left, y0 + 10}, {width - right, y0 + panel_h - 20}, cv::Scalar(200, 200, 200));
    cv::putText(img, std::string("c").append(std::to_string(c)), {5, y0 + panel_h / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
    for (int k = 1; k < n; ++k) {
      cv::line(img, {px(k - 1), py(a(k - 1, c))}, {px(k), py(a(k, c))}, cv::Scalar(0, 0, 0), 2);
      if (b.size() && k < b.rows() && k % 2)
        cv::line(img, {px(k - 1), py(b(k - 1, c))}, {px(k), py(b(k, c))}, cv::Scalar(0, 0, 220), 2);
    }
  }
  std::string legend = name_a;
  legend += " (black)";
  if (b.size()) {
    legend += ", ";
    legend += name_b;
    legend += " (red, dashed)";
  }
  cv::putText(img, legend, {left, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  RgbImage out{rgb.cols, rgb.rows, std::vector<std::uint8_t>(rgb.data, rgb.data + rgb.total() * 3)};
  return out;
}

}  // namespace talkhead
