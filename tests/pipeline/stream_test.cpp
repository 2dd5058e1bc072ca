// Live animation: frames as the audio comes, the same for any piece size, equal to the offline
// dnn-stream synthesis, and decided within the look-ahead.
#include "pipeline/stream.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "audio/mfcc.hpp"
#include "core/error.hpp"
#include "media/media.hpp"
#include "small_model.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

const TalkingHeadModel& model() { return test::small_model(); }

std::vector<StreamFrame> stream(const Audio& audio, std::size_t piece) {
  StreamAnimator s(model());
  std::vector<StreamFrame> out;
  for (std::size_t at = 0; at < audio.samples.size(); at += piece) {
    auto f = s.push(audio.samples.data() + at, std::min(piece, audio.samples.size() - at));
    out.insert(out.end(), f.begin(), f.end());
  }
  auto f = s.finish();
  out.insert(out.end(), f.begin(), f.end());
  return out;
}

}  // namespace

TEST(Stream, AnyPieceSizeGivesTheSameFramesAsOfflineSynthesis) {
  const Audio audio = decode_audio(test::mini_corpus() / "video" / "bbaf3s.mpg", 16000);
  const auto whole = stream(audio, audio.samples.size());
  const Mfcc mfcc;
  const std::size_t frames = mfcc.frames_for(audio);
  ASSERT_EQ(whole.size(), frames);
  StreamAnimator probe(model());
  EXPECT_LE(probe.lookahead_ms(), 200.0);
  for (std::size_t piece : {std::size_t{1}, std::size_t{160}, std::size_t{4000}}) {
    SCOPED_TRACE(piece);
    const auto f = stream(audio, piece);
    ASSERT_EQ(f.size(), frames);
    for (std::size_t k = 0; k < frames; ++k) {
      EXPECT_EQ(f[k].index, k);
      EXPECT_EQ(f[k].params, whole[k].params);
      EXPECT_EQ(f[k].landmarks, whole[k].landmarks);
      EXPECT_EQ(f[k].cue, whole[k].cue);
      EXPECT_EQ(f[k].latency_ms, whole[k].latency_ms);
      EXPECT_LE(f[k].latency_ms, probe.lookahead_ms());
    }
  }
  // Offline, the same network over the whole sentence.
  const FeatureMatrix features = mfcc.compute(audio, frames, "bbaf3s");
  const SynthesisResult offline = model().animate("dnn-stream", features, std::vector<FrameLabel>(frames, {"SIL", "sil"}));
  for (std::size_t k = 0; k < frames; ++k) {
    const Eigen::RowVectorXd expected = offline.params.row(static_cast<Eigen::Index>(k)) + model().mean_offset();
    EXPECT_LT((whole[k].params - expected).cwiseAbs().maxCoeff(), 1e-3 * (1.0 + expected.cwiseAbs().maxCoeff()))
        << "frame " << k;
  }
  EXPECT_EQ(whole[0].landmarks.size(), 2 * static_cast<Eigen::Index>(probe.landmark_ids().size()));
  EXPECT_EQ(whole.front().latency_ms, probe.lookahead_ms());
  EXPECT_LT(whole.back().latency_ms, probe.lookahead_ms());
}

TEST(Stream, SilenceAndMisuseAreClearErrors) {
  StreamAnimator s(model());
  std::vector<float> zeros(16000, 0.0f);
  s.push(zeros.data(), zeros.size());  // frames of silence come out as they are decided
  EXPECT_THROW(s.finish(), InputError);
  EXPECT_THROW(s.push(zeros.data(), 1), std::logic_error);
  StreamAnimator empty(model());
  EXPECT_THROW(empty.finish(), InputError);
}

TEST(Stream, ALowerFaceModelStreamsAll68PointsTheRestFromItsBackgroundFrame) {
  ASSERT_LT(model().aam().points().size(), 68u);  // the default point set: jaw, nose, lips
  ASSERT_EQ(model().background_landmarks().rows(), 68);
  const Audio audio = decode_audio(test::mini_corpus() / "video" / "bbaf3s.mpg", 16000);
  StreamAnimator s(model());
  auto frames = s.push(audio.samples.data(), audio.samples.size());
  ASSERT_FALSE(frames.empty());
  ASSERT_EQ(s.landmark_ids().size(), 68u);
  EXPECT_EQ(s.landmark_ids().front(), 0);
  EXPECT_EQ(s.landmark_ids().back(), 67);
  const auto& ids = model().aam().points().indices;
  const Shape drawn = model().background_pose().apply(model().aam().shape_of(frames[5].params.transpose()));
  ASSERT_EQ(frames[5].landmarks.size(), 136);
  for (int p = 0; p < 68; ++p) {
    const auto at = std::find(ids.begin(), ids.end(), p);
    const Eigen::RowVector2d expected = at == ids.end() ? Eigen::RowVector2d(model().background_landmarks().row(p))
                                                        : Eigen::RowVector2d(drawn.row(at - ids.begin()));
    EXPECT_NEAR(frames[5].landmarks[2 * p], expected[0], 1e-9) << "point " << p;
    EXPECT_NEAR(frames[5].landmarks[2 * p + 1], expected[1], 1e-9) << "point " << p;
  }
  // Points of the face outline and the eyes lie where a face is: inside the frame.
  const Eigen::RowVectorXd& l = frames[5].landmarks;
  for (int p = 0; p < 68; ++p) {
    EXPECT_GT(l[2 * p], 0.0);
    EXPECT_LT(l[2 * p], model().background().width);
  }
}
