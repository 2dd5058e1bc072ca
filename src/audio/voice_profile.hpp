// Whether speech sounds like the speaker a model learnt from: the audio networks map the
// speaker's own voice to the speaker's mouth, and a voice far from it (another person, a
// pitch-shifted take, text-to-speech) drives them much worse than the phones do
// (docs/methods.md, "Which method for which voice").
//
// A profile holds a sample of the speaker's speech frames (MFCC rows, whitened by their
// covariance) and the typical distance of the speaker's own held-out speech to it. An
// utterance's distance is the mean over its speech frames of the root mean square distance of
// each frame to its kNearest nearest frames of the sample (in whitened units); its ratio
// divides that by the median distance of the speaker's own held-out utterances, so the
// speaker's unseen speech lies near 1, and a voice is taken as foreign above foreign_above():
// kForeignRatio for a profile of the speaker's own voice, kForeignRatioLearntVoices for one
// whose sample holds other voices of the speaker too (the networks learnt them: --dnn-voices,
// and they follow such voices better than the phones do). A nearest-neighbour distance, not one
// Gaussian's: the speaker's frames lie on a thin, curved set that a voice of the same loudness
// and spectral tilt can miss by far (the margin and the measure were chosen on s1's validation
// sentences re-voiced, docs/methods.md).
//
// Contract: build() requires at least max(kMinFrames, width + 1) rows of finite MFCC, all of
// one width, whose covariance can be whitened (std::invalid_argument otherwise); the sample is
// the frames thinned evenly (deterministic). calibrate() requires at least one utterance with
// kMinFrames or more frames and 1 < foreign_above < kMaxForeignRatio. distance() and ratio()
// require frames of the profile's width; they return nullopt for fewer than kMinFrames frames
// (too little speech to judge) or a non-finite distance, and ratio() for an uncalibrated
// profile too. An empty profile (default-constructed,
// or read from a model trained without one) judges nothing. Immutable once calibrated; safe to
// share across threads.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/binary.hpp"

namespace talkhead {

class VoiceProfile {
 public:
  static constexpr std::size_t kSampleFrames = 4000;  // the speaker's frames kept
  static constexpr int kNearest = 5;
  static constexpr std::size_t kMinFrames = 25;       // one second of speech
  // Frames of an utterance read at most (evenly spaced): a long take is judged on a sample.
  static constexpr std::size_t kMaxJudgedFrames = 3000;
  static constexpr double kForeignRatio = 1.12;
  static constexpr double kForeignRatioLearntVoices = 1.5;
  static constexpr double kMaxForeignRatio = 100;
  // Bounds of a calibrated profile's median that read() accepts (whitened units: the
  // speaker's own speech lies near 1-5).
  static constexpr double kMinOwnMedian = 1e-6, kMaxOwnMedian = 1e6;

  VoiceProfile() = default;
  static VoiceProfile build(const Eigen::MatrixXd& speaker_frames);
  // The speaker's own held-out utterances (their speech frames, one matrix each); those with
  // fewer than kMinFrames frames do not count. `foreign_above` > 1 (kForeignRatio or
  // kForeignRatioLearntVoices).
  void calibrate(const std::vector<Eigen::MatrixXd>& own_utterances, double foreign_above = kForeignRatio);

  bool empty() const { return sample_.rows() == 0; }
  bool calibrated() const { return own_median_ > 0; }
  Eigen::Index width() const { return mean_.size(); }
  double own_median() const { return own_median_; }
  double foreign_above() const { return foreign_above_; }
  std::optional<double> distance(const Eigen::MatrixXd& frames) const;
  std::optional<double> ratio(const Eigen::MatrixXd& frames) const;
  // ratio() above foreign_above().
  bool is_foreign(double ratio) const { return ratio > foreign_above_; }

  // The profile's fields (an empty one as empty matrices); read() checks shapes, finiteness,
  // and that the whitening is lower triangular with a positive diagonal.
  void write(BinaryWriter& w) const;
  static VoiceProfile read(BinaryReader& r);

 private:
  Eigen::RowVectorXd mean_;
  Eigen::MatrixXd whiten_;  // lower-triangular L with L L^T = the covariance's inverse
  Eigen::MatrixXd sample_;  // whitened frames, one per row
  Eigen::VectorXd sample_sq_;
  double own_median_ = 0;
  double foreign_above_ = kForeignRatio;
};

}  // namespace talkhead
