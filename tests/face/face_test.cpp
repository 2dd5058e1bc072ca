#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <Eigen/QR>
#include <fstream>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "face/aam.hpp"
#include "face/landmarks.hpp"
#include "face/pca.hpp"
#include "face/procrustes.hpp"
#include "face/warp.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

Shape square() {
  Shape s(4, 2);
  s << 0, 0, 1, 0, 1, 1, 0, 1;
  return s;
}

// A smooth synthetic image: value depends on position, so warps can be checked pixel by pixel.
RgbImage gradient_image(int w, int h) {
  RgbImage im{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto* p = im.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(x * 255 / (w - 1));
      p[1] = static_cast<std::uint8_t>(y * 255 / (h - 1));
      p[2] = static_cast<std::uint8_t>(128 + 100 * std::sin(0.1 * x) * std::cos(0.1 * y));
    }
  return im;
}

}  // namespace

TEST(Procrustes, RecoversAKnownSimilarity) {
  Shape s(5, 2);
  s << 0, 0, 2, 0, 2, 1, 0, 1, 1, 3;
  Similarity t{1.3 * std::cos(0.4), 1.3 * std::sin(0.4), 5, -2};
  Similarity fit = fit_similarity(s, t.apply(s));
  EXPECT_NEAR(fit.a, t.a, 1e-12);
  EXPECT_NEAR(fit.b, t.b, 1e-12);
  EXPECT_NEAR(fit.tx, 5, 1e-12);
  EXPECT_NEAR(fit.ty, -2, 1e-12);
  EXPECT_NEAR((fit.inverse().apply(t.apply(s)) - s).norm(), 0, 1e-12);
}

TEST(Procrustes, SimilarCopiesShareOneMean) {
  Shape base(4, 2);
  base << 0, 0, 3, 0, 3, 1, 0, 2;
  std::vector<Shape> copies;
  for (int i = 0; i < 5; ++i) copies.push_back(Similarity{0.5 + i * std::cos(i), i * std::sin(i), 10.0 * i, -3.0 * i}.apply(base));
  auto r = generalized_procrustes(copies);
  EXPECT_NEAR(r.mean.norm(), 1.0, 1e-12);
  EXPECT_NEAR(r.mean.colwise().mean().norm(), 0.0, 1e-12);
  for (std::size_t i = 0; i < copies.size(); ++i) EXPECT_NEAR((r.to_mean[i].apply(copies[i]) - r.mean).norm(), 0, 1e-9);
}

TEST(Delaunay, SquareWithCentreGivesFourTriangles) {
  Shape s(5, 2);
  s << 0, 0, 10, 0, 10, 10, 0, 10, 5, 5;
  auto t = delaunay(s);
  ASSERT_EQ(t.size(), 4u);
  for (const auto& tri : t) EXPECT_NE(std::find(tri.begin(), tri.end(), 4), tri.end());
  EXPECT_THROW(delaunay(square().topRows(2)), std::invalid_argument);
}

TEST(PiecewiseAffineWarp, RecoversAKnownAffineMap) {
  // Reference: a 5-point shape in a 60x60 frame. Target: the same under an affine map (not a
  // similarity). The image's red channel is x and green is y exactly (256 x 256 ramps, which
  // bilinear interpolation reproduces exactly), so sampling reads back the position each
  // reference pixel was mapped to.
  Shape ref(5, 2);
  ref << 5, 5, 50, 8, 52, 50, 8, 48, 30, 28;
  Eigen::Matrix2d A;
  A << 1.2, 0.3, -0.2, 0.9;
  Eigen::Vector2d t(60, 70);
  Shape target = (ref * A.transpose()).rowwise() + t.transpose();
  PiecewiseAffineWarp warp(ref, delaunay(ref), 60, 60);
  RgbImage image{256, 256, std::vector<std::uint8_t>(256 * 256 * 3, 0)};
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      image.pixel(x, y)[0] = static_cast<std::uint8_t>(x);
      image.pixel(x, y)[1] = static_cast<std::uint8_t>(y);
    }
  Eigen::VectorXd g = warp.sample(image, target);
  double worst = 0;
  for (std::size_t i = 0; i < warp.pixel_count(); ++i) {
    Eigen::Vector2d p = warp.pixel(i).cast<double>() + Eigen::Vector2d(0.5, 0.5);
    Eigen::Vector2d q = A * p + t;  // where the pixel centre must land
    Eigen::Vector2d read(g[3 * i] + 0.5, g[3 * i + 1] + 0.5);
    worst = std::max(worst, (read - q).norm());
  }
  EXPECT_GT(warp.pixel_count(), 1500u);
  EXPECT_LT(worst, 0.5);
  EXPECT_LT(worst, 1e-6);  // in fact exact: the map is affine within every triangle
}

TEST(PiecewiseAffineWarp, PaintThenSampleReturnsTheTexture) {
  Shape ref(4, 2);
  ref << 2, 2, 40, 2, 40, 40, 2, 40;
  PiecewiseAffineWarp warp(ref, delaunay(ref), 44, 44);
  RgbImage image = gradient_image(100, 100);
  Shape at = ref.array() + 20.0;  // a translation: resampling is exact at pixel centres
  Eigen::VectorXd g = warp.sample(image, at);
  RgbImage canvas{100, 100, std::vector<std::uint8_t>(100 * 100 * 3, 0)};
  warp.paint(g, at, canvas);
  Eigen::VectorXd back = warp.sample(canvas, at);
  EXPECT_LT((back - g).cwiseAbs().maxCoeff(), 1.0 + 1e-9);
}

// A shape far outside the image (or not finite), as a damaged model can give, paints nothing
// and samples the border: no integer overflow (found by fuzz_model_content).
TEST(PiecewiseAffineWarp, FarOffOrNonFiniteShapesPaintNothing) {
  Shape ref(4, 2);
  ref << 2, 2, 40, 2, 40, 40, 2, 40;
  PiecewiseAffineWarp warp(ref, delaunay(ref), 44, 44);
  const RgbImage image = gradient_image(100, 100);
  const Eigen::VectorXd g = warp.sample(image, ref);
  for (double v : {1.5e30, -1.5e30, std::numeric_limits<double>::quiet_NaN()}) {
    Shape far = ref.array() + v;
    RgbImage canvas = image;
    warp.paint(g, far, canvas);
    EXPECT_EQ(canvas.data, image.data) << v;
    EXPECT_TRUE(warp.sample(image, far).allFinite()) << v;
  }
}

TEST(Pca, KeepsTheRequestedVarianceAndNoMore) {
  // Exactly uncorrelated columns with variances 100, 10, 1, 0.1 (total 111.1).
  std::srand(3);
  Eigen::MatrixXd R = Eigen::MatrixXd::Random(400, 4);
  R = R.rowwise() - R.colwise().mean();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(R);
  Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(400, 4);  // orthonormal, zero mean
  Eigen::MatrixXd X(400, 4);
  for (int j = 0; j < 4; ++j) X.col(j) = Q.col(j) * std::sqrt(399 * std::pow(10.0, 2 - j));
  X = X.rowwise() + Eigen::RowVector4d(1, 2, 3, 4);
  EXPECT_EQ(Pca::fit(X, 0.95).size(), 2);   // 110 / 111.1 = 0.990
  Pca p = Pca::fit(X, 0.995);              // needs 111 / 111.1
  EXPECT_EQ(p.size(), 3);
  EXPECT_NEAR(p.variances[0], 100, 1e-9);
  EXPECT_NEAR(p.variances[2], 1, 1e-9);
  EXPECT_GE(p.retained(), 0.995);
  EXPECT_NEAR((p.basis.transpose() * p.basis - Eigen::MatrixXd::Identity(3, 3)).norm(), 0, 1e-9);
  EXPECT_EQ(Pca::fit(X, 1.0).size(), 4);
  // Gram path (fewer samples than dimensions): reconstruction of a training sample is exact.
  Eigen::MatrixXd tall = Eigen::MatrixXd::Random(3, 10);
  Pca g = Pca::fit(tall, 1.0);
  EXPECT_LE(g.size(), 2);
  Eigen::VectorXd x = tall.row(1).transpose();
  EXPECT_NEAR((g.reconstruct(g.project(x)) - x).norm(), 0, 1e-9);
}

TEST(PointSet, DefaultIsOutlineNoseLips) {
  auto p = PointSet::lower_face();
  EXPECT_EQ(p.size(), 46u);
  EXPECT_EQ(p.indices.front(), 0);
  EXPECT_EQ(p.indices.back(), 67);
  EXPECT_EQ(PointSet::parse("0-16,48-67").size(), 37u);
  EXPECT_THROW(PointSet::parse("0-99"), UsageError);
  EXPECT_THROW(PointSet::parse("x"), UsageError);
  EXPECT_THROW(PointSet::parse("3"), UsageError);
}

TEST(Pts, RoundTripAndBadFiles) {
  auto dir = test::temp_dir("pts");
  Shape s(3, 2);
  s << 1.5, 2.25, 100.125, 7, 3, 4;
  write_pts(dir / "a.pts", s);
  EXPECT_EQ(read_pts(dir / "a.pts"), s);
  auto bad = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    EXPECT_THROW(read_pts(dir / name), InputError) << name;
  };
  bad("empty.pts", "");
  bad("noversion.pts", "n_points: 1\n{\n1 2\n}\n");
  bad("short.pts", "version: 1\nn_points: 3\n{\n1 2\n}\n");
  bad("nan.pts", "version: 1\nn_points: 1\n{\nnan 2\n}\n");
  bad("text.pts", "version: 1\nn_points: 1\n{\none two\n}\n");
  bad("negative.pts", "version: 1\nn_points: -4\n{\n}\n");
  EXPECT_THROW(read_pts(dir / "missing.pts"), InputError);
}

TEST(LandmarkDetector, FindsTheGridSpeakerAndTracksHim) {
  LandmarkDetector d;
  Video v = decode_video(test::mini_video("bbaf3s"), {25.0, true});
  auto first = d.detect(v.frames[0].image);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->rows(), 68);
  // The face is in the middle of the 360x288 frame; the mouth (48-67) is below the nose tip (30).
  EXPECT_GT((*first)(30, 0), 120);
  EXPECT_LT((*first)(30, 0), 240);
  EXPECT_GT((*first)(57, 1), (*first)(30, 1));
  Shape tracked = d.track(v.frames[1].image, *first);
  auto detected = d.detect(v.frames[1].image);
  ASSERT_TRUE(detected);
  EXPECT_LT(std::sqrt((tracked - *detected).rowwise().squaredNorm().mean()), 2.0);
  RgbImage blank{64, 64, std::vector<std::uint8_t>(64 * 64 * 3, 90)};
  EXPECT_FALSE(d.detect(blank));
}

TEST(AppearanceModel, TooFewPrototypesIsAnError) {
  RgbImage im = gradient_image(50, 50);
  Shape s = Shape::Zero(68, 2);
  EXPECT_THROW(AppearanceModel::build({im, im}, {s, s}, {}), InputError);
}

// A three-point record asking for a 4096 x 4096 reference frame with a 1-pixel texture: its
// warp tables would cost millions of pixel tests, so it is refused before they are built.
TEST(AppearanceModel, ARecordWithAFrameFarLargerThanItsTextureIsRefused) {
  BinaryWriter w;
  w.put<std::uint64_t>(3);
  for (int i = 0; i < 3; ++i) w.put<std::int32_t>(i);
  w.put<double>(0.99);
  w.put<double>(1.0);
  w.put<std::int32_t>(0);
  for (int rows : {6, 3, 2}) {  // shape, texture, combined PCA: one mode each
    w.put_matrix(Eigen::MatrixXd::Zero(rows, 1));
    w.put_matrix(Eigen::MatrixXd::Ones(rows, 1));
    w.put_matrix(Eigen::MatrixXd::Ones(1, 1));
    w.put<double>(1.0);
  }
  w.put<double>(1.0);
  Eigen::MatrixXd reference(3, 2);
  reference << 0, 0, 4000, 0, 0, 4000;
  w.put_matrix(reference);
  w.put<std::uint64_t>(1);
  for (int i = 0; i < 3; ++i) w.put<std::int32_t>(i);
  w.put<std::int32_t>(4096);
  w.put<std::int32_t>(4096);
  w.put_matrix(Eigen::MatrixXd::Zero(5, 3));
  w.put_matrix(Eigen::MatrixXd::Zero(5, 1));
  const char magic[8] = {'T', 'H', 'A', 'A', 'M', '\0', '\0', '\0'};
  std::string record;
  write_record(record, magic, 2, w.bytes());
  std::size_t pos = 0;
  try {
    AppearanceModel::read(record, pos, "hostile.aam");
    FAIL() << "read a frame far larger than its texture";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("far larger than its texture"), std::string::npos) << e.what();
  }
}
