// The AAM fit on footage of another camera (720 lines at 60 fps: a fit at that size under the
// sanitizers would take minutes).
#include <gtest/gtest.h>

#include <cmath>

#include "frontend/mini_aam.hpp"
#include "media/media.hpp"
#include "test_paths.hpp"

using namespace talkhead;
using test::mini_aam;

// Footage of another camera: the sentence at 720 lines and 60 frames a second, resampled to the
// model's 25 Hz and fitted by the AAM of the corpus' 288 lines, follows the same mouth.
TEST(AppearanceModel, A720pSixtyFpsTakeOfASentenceFitsAsTheSentenceDoes) {
  const auto& m = mini_aam();
  const auto video = test::mini_video("lrae3s");
  const Video src = decode_video(video);
  const double scale = 2.5;  // 360x288 -> 900x720
  std::vector<RgbImage> sixty;
  for (int j = 0; j < static_cast<int>(src.frames.size()) * 60 / 25; ++j) {
    const auto k = std::min(src.frames.size() - 1, static_cast<std::size_t>(std::lround(j * 25.0 / 60)));
    sixty.push_back(scale_image(src.frames[k].image, 900, 720));
  }
  const auto dir = test::temp_dir("hd");
  write_mp4(dir / "hd.mp4", sixty, 60.0, nullptr);
  LandmarkDetector detector;
  const SentenceFit hd = fit_sentence(m.aam, dir / "hd.mp4", detector);
  const SentenceFit sd = fit_sentence(m.aam, video, detector);
  ASSERT_EQ(hd.params.rows(), sd.params.rows());
  EXPECT_EQ(std::count(hd.failed.begin(), hd.failed.end(), true), 0);
  // Inner-lip opening (points 62 and 66), scaled back to the corpus' size.
  Eigen::VectorXd open_hd(sd.params.rows()), open_sd(sd.params.rows());
  double points = 0;
  for (Eigen::Index k = 0; k < sd.params.rows(); ++k) {
    const auto& h = hd.landmarks68[k];
    const auto& s = sd.landmarks68[k];
    open_hd[k] = (h.row(66) - h.row(62)).norm() / scale;
    open_sd[k] = (s.row(66) - s.row(62)).norm();
    points += (h / scale - s).rowwise().norm().mean();
  }
  const auto centred = [](Eigen::VectorXd v) { return (v.array() - v.mean()).matrix(); };
  const double r = centred(open_hd).dot(centred(open_sd)) / (centred(open_hd).norm() * centred(open_sd).norm());
  EXPECT_GT(r, 0.9) << "opening correlation, 720p60 against the original";
  EXPECT_LT(points / sd.params.rows(), 2.0) << "mean point distance, px at 288 lines";
}
