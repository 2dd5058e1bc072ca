// MFCC at the video frame rate, computed by sphinxbase's front end (fe).
//
// Alignment convention: feature frame k is the window of `window_s` seconds centred on the
// centre of video frame k, (k + 0.5) * hop_s. With the defaults (60 ms window, 40 ms hop)
// frame k covers [40k - 10, 40k + 50) ms. Audio before 0 and after the end is filled by
// mirroring the signal, so the first and last frames are padded, never dropped, and the
// number of feature frames equals the number of video frames asked for.
#pragma once
#include <Eigen/Core>
#include <string>

#include "media/media.hpp"

namespace talkhead {

inline constexpr double kMinFrequencyWarp = 0.5, kMaxFrequencyWarp = 2.0;

struct MfccOptions {
  int sample_rate = 16000;     // audio is resampled to this rate first
  double window_s = 0.060;     // analysis window (Hamming)
  double hop_s = 0.040;        // = 1 / video fps
  int num_ceps = 20;           // coefficients returned per frame
  int num_filters = 40;        // mel filters
  double low_hz = 133.3334;    // lower edge of the filterbank
  double high_hz = 6855.4976;  // upper edge (must be below sample_rate / 2)
  int lifter = 0;              // sinusoidal lifter length, 0 = none
  double pre_emphasis = 0.97;
  bool include_c0 = true;      // c0 (log energy) as the first coefficient; else c1..cN
  bool cepstral_mean_norm = false;  // subtract the per-sentence mean of each coefficient
  std::string transform = "dct";    // sphinxbase transform: legacy, dct or htk
  // Vocal-tract-length normalisation (sphinxbase's inverse_linear warp): the mel filters'
  // centres are placed as for frequencies divided by frequency_warp, between the same band
  // edges, so above 1 a voice's frequencies read lower (a 1250 Hz tone read with 1.25 looks
  // like 1170 Hz unwarped), below 1 higher. 1: none.
  double frequency_warp = 1.0;
  // Throws InputError("options: ...") if inconsistent.
  void validate() const;
};

// Row k holds the coefficients of frame k; rows = frame_count.
using FeatureMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class Mfcc {
 public:
  explicit Mfcc(MfccOptions options = {});
  // Features of `audio` (already at options.sample_rate) for `frame_count` frames.
  // `origin` names the source in errors (silent audio, wrong rate, too short).
  FeatureMatrix compute(const Audio& audio, std::size_t frame_count, const std::string& origin) const;
  // Frame count for audio with no video: ceil(duration / hop).
  std::size_t frames_for(const Audio& audio) const;
  // The same for `samples` samples at options().sample_rate.
  std::size_t frames_for(std::size_t samples) const;
  const MfccOptions& options() const { return options_; }
  // A short string of every setting, for cache keys.
  std::string settings_key() const;

 private:
  MfccOptions options_;
};

}  // namespace talkhead
