// MFCC of audio that arrives in pieces: the same rows as Mfcc::compute() of the
// whole, each as soon as its window is complete, whatever the sizes of the pieces.
//
// Row k covers samples [k*hop - (win - hop)/2, k*hop + (win + hop)/2) (Mfcc's convention:
// centred on video frame k), so it is complete (win + hop)/2 samples after frame k starts,
// that is (win - hop)/2 after the frame ends: 10 ms at the defaults. The audio before 0 is
// the mirror of its start; finish() mirrors the end and gives the rows left, up to
// ceil(duration / hop) rows in all, as Mfcc::frames_for().
//
// Contract: options as Mfcc's with cepstral_mean_norm off (InputError("options", ...));
// push() after finish() is a std::logic_error; finish() throws InputError("audio", ...) for
// no samples or silent audio.
#pragma once
#include <cstddef>
#include <memory>
#include <vector>

#include "audio/mfcc.hpp"

namespace talkhead {

class MfccStream {
 public:
  explicit MfccStream(MfccOptions options = {});
  ~MfccStream();
  // Samples at options.sample_rate, in [-1, 1]; returns the rows completed by them.
  FeatureMatrix push(const float* samples, std::size_t count);
  // The end of the audio: the rows still to come.
  FeatureMatrix finish();
  const MfccOptions& options() const { return options_; }
  std::size_t samples() const { return samples_; }
  std::size_t rows() const { return rows_; }
  // Samples after a frame's end that its row needs ((win - hop) / 2).
  std::size_t lookahead_samples() const;

 private:
  FeatureMatrix feed(const std::vector<short>& pcm);
  FeatureMatrix rows_since(std::size_t first, const FeatureMatrix& all) const;
  struct Front;
  MfccOptions options_;
  std::unique_ptr<Front> fe_;
  std::vector<float> head_;     // the first 2 * win samples (short audio)
  std::vector<float> pending_;  // samples before the lead can be mirrored
  std::vector<short> tail_;  // the last win + 1 samples as PCM (the mirrored end)
  std::size_t samples_ = 0, rows_ = 0;
  long long hop_ = 0, win_ = 0, lead_ = 0;
  bool started_ = false, finished_ = false;
  double peak_ = 0;
};

}  // namespace talkhead
