// Live animation: frames as the audio comes, the same for any piece size, equal to the offline
// dnn-stream synthesis, and decided within the look-ahead.
#include "pipeline/stream.hpp"

#include <gtest/gtest.h>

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
