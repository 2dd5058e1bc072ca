// Parameters back to pictures: known-answer cases for the compositing and file output, and
// faces rendered from an AAM of real frames.
#include "render/render.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include "media/media.hpp"

#include "core/error.hpp"
#include "face/landmarks.hpp"
#include "media/media.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

RgbImage solid(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  RgbImage im;
  im.width = w;
  im.height = h;
  im.data.resize(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t k = 0; k < im.data.size(); k += 3) {
    im.data[k] = r;
    im.data[k + 1] = g;
    im.data[k + 2] = b;
  }
  return im;
}

}  // namespace

TEST(Render, SideBySidePutsLeftThenRight) {
  const RgbImage both = side_by_side(solid(3, 2, 255, 0, 0), solid(4, 2, 0, 0, 255));
  ASSERT_EQ(both.width, 7);
  ASSERT_EQ(both.height, 2);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) EXPECT_EQ(both.pixel(x, y)[0], 255);
    for (int x = 3; x < 7; ++x) EXPECT_EQ(both.pixel(x, y)[2], 255);
  }
}

TEST(Render, PngRoundTripsExactlyAndAMissingDirectoryIsNamed) {
  RgbImage im = solid(5, 4, 10, 20, 30);
  im.pixel(2, 1)[0] = 200;
  const auto dir = test::temp_dir("render-png");
  write_png(dir / "a.png", im);
  // Read back by FFmpeg's PNG decoder (a still image is a one-frame video to it).
  const Video v = decode_video(dir / "a.png");
  ASSERT_EQ(v.frames.size(), 1u);
  const RgbImage& back = v.frames[0].image;
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 4);
  EXPECT_EQ(back.data, im.data);
  try {
    write_png(dir / "no" / "such" / "b.png", im);
    ADD_FAILURE() << "wrote into a missing directory";
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("b.png"), std::string::npos) << e.what();
  }
}

TEST(Render, PlotDrawsBothSeries) {
  Eigen::MatrixXd a(50, 3), b(50, 3);
  for (int t = 0; t < 50; ++t)
    for (int c = 0; c < 3; ++c) {
      a(t, c) = std::sin(0.2 * t + c);
      b(t, c) = std::cos(0.2 * t + c);
    }
  const RgbImage p = plot_series(a, b, 3, "synthesis", "truth");
  ASSERT_GT(p.width, 0);
  ASSERT_GT(p.height, 0);
  // Not one colour: the curves and legend are drawn.
  std::size_t differ = 0;
  for (std::size_t k = 3; k < p.data.size(); k += 3) differ += p.data[k] != p.data[0];
  EXPECT_GT(differ, 100u);
}

// An AAM of 4 frames of one embedded video renders faces onto a background: the frame changes
// only around the face, and the mean face at a frame's own pose resembles that frame.
TEST(Render, FacesLandOnTheBackgroundAtTheirPose) {
  Video v = decode_video(test::mini_corpus() / "video" / "bbaf3s.mpg", {kFrameRate, true});
  std::vector<RgbImage> images;
  std::vector<Shape> shapes;
  LandmarkDetector detector;
  for (std::size_t k : {0u, 20u, 40u, 60u}) {
    auto s = detector.detect(v.frames.at(k).image);
    ASSERT_TRUE(s.has_value());
    images.push_back(v.frames[k].image);
    shapes.push_back(*s);
  }
  AamOptions o;
  o.texture_scale = 0.5;
  const AppearanceModel aam = AppearanceModel::build(images, shapes, o);
  const RgbImage& background = images[0];
  const AamFit fit = aam.project(background, aam.points().select(shapes[0]));
  Eigen::MatrixXd params = Eigen::MatrixXd::Zero(2, aam.params());
  const auto frames = render_faces(aam, params, {fit.pose}, background);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].data, frames[1].data);  // same parameters, same frame
  ASSERT_EQ(frames[0].width, background.width);
  // Changed pixels lie inside the face's bounding box (a few pixels of margin).
  const Shape face = fit.pose.apply(aam.shape_of(Eigen::VectorXd::Zero(aam.params())));
  const double x0 = face.col(0).minCoeff() - 3, x1 = face.col(0).maxCoeff() + 3;
  const double y0 = face.col(1).minCoeff() - 3, y1 = face.col(1).maxCoeff() + 3;
  std::size_t inside = 0, outside = 0;
  double err = 0;
  for (int y = 0; y < background.height; ++y)
    for (int x = 0; x < background.width; ++x) {
      const bool changed = std::memcmp(frames[0].pixel(x, y), background.pixel(x, y), 3) != 0;
      const bool in = x >= x0 && x <= x1 && y >= y0 && y <= y1;
      (in ? inside : outside) += changed;
      if (in) err += std::abs(frames[0].pixel(x, y)[1] - background.pixel(x, y)[1]);
    }
  EXPECT_GT(inside, 500u);
  EXPECT_EQ(outside, 0u);
  // The mean face of 4 frames of the same speaker is close to frame 0 (mean green error).
  EXPECT_LT(err / ((x1 - x0) * (y1 - y0)), 25.0);
}
