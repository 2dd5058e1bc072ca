#include "audio/mfcc.hpp"

#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>

#include "audio/sphinx_fe.hpp"
#include "core/error.hpp"

namespace talkhead {

void MfccOptions::validate() const {
  auto bad = [](const std::string& what) { throw InputError("options", what); };
  if (sample_rate < 4000 || sample_rate > 192000) bad("sample rate must be between 4000 and 192000 Hz");
  if (!(hop_s > 0) || !(window_s >= hop_s / 4) || window_s > 1.0) bad("window and hop must be positive, window <= 1 s");
  if (std::abs(1.0 / hop_s - std::round(1.0 / hop_s)) > 1e-6) bad("hop must be 1/N seconds (sphinxbase frame rate is an integer)");
  if (num_ceps < 1 || num_ceps > num_filters) bad("number of coefficients must be between 1 and the number of filters");
  if (num_filters < 2 || num_filters > 256) bad("number of mel filters must be between 2 and 256");
  if (!(low_hz >= 0) || !(high_hz > low_hz) || high_hz > sample_rate / 2.0) bad("filterbank range must satisfy 0 <= low < high <= rate/2");
  if (lifter < 0) bad("lifter must be >= 0");
  if (!(pre_emphasis >= 0 && pre_emphasis < 1)) bad("pre-emphasis must be in [0, 1)");
  if (!(frequency_warp >= kMinFrequencyWarp && frequency_warp <= kMaxFrequencyWarp))
    bad("frequency warp must be between 0.5 and 2");
  if (transform != "legacy" && transform != "dct" && transform != "htk") bad("transform must be legacy, dct or htk");
}

Mfcc::Mfcc(MfccOptions options) : options_(std::move(options)) { options_.validate(); }

std::size_t Mfcc::frames_for(const Audio& audio) const {
  return static_cast<std::size_t>(std::ceil(audio.duration() / options_.hop_s - 1e-9));
}

std::size_t Mfcc::frames_for(std::size_t samples) const {
  const double seconds = static_cast<double>(samples) / options_.sample_rate;
  return static_cast<std::size_t>(std::ceil(seconds / options_.hop_s - 1e-9));
}

std::string Mfcc::settings_key() const {
  const auto& o = options_;
  std::ostringstream s;
  s.precision(10);
  s << "mfcc1:" << o.sample_rate << ':' << o.window_s << ':' << o.hop_s << ':' << o.num_ceps << ':' << o.num_filters
    << ':' << o.low_hz << ':' << o.high_hz << ':' << o.lifter << ':' << o.pre_emphasis << ':' << o.include_c0 << ':'
    << o.cepstral_mean_norm << ':' << o.transform;
  if (o.frequency_warp != 1.0) s << ":w" << o.frequency_warp;  // keys of unwarped features unchanged
  return s.str();
}

FeatureMatrix Mfcc::compute(const Audio& audio, std::size_t frame_count, const std::string& origin) const {
  const auto& o = options_;
  if (audio.sample_rate != o.sample_rate)
    throw InputError(origin, "audio is at " + std::to_string(audio.sample_rate) + " Hz, MFCC expects " +
                                 std::to_string(o.sample_rate) + " Hz");
  if (frame_count == 0) throw InputError(origin, "no frames to compute");
  if (audio.samples.empty()) throw InputError(origin, "no audio samples");
  double peak = 0;
  for (float s : audio.samples) peak = std::max(peak, static_cast<double>(std::abs(s)));
  if (peak < 1.0 / 32768) throw InputError(origin, "audio is silent (all samples zero)");
  // Too-short audio cannot stand for the frames asked of it: allow two frames of slack.
  if (audio.duration() + 2 * o.hop_s < frame_count * o.hop_s)
    throw InputError(origin, "audio (" + std::to_string(audio.duration()) + " s) is shorter than its " +
                                 std::to_string(frame_count) + " video frames");

  const long long hop = std::llround(o.hop_s * o.sample_rate);
  const long long win = std::llround(o.window_s * o.sample_rate);
  const long long lead = (win - hop) / 2;  // samples before frame 0's start in the window
  int nfft = 1;
  while (nfft < win) nfft *= 2;
  const long long total = (static_cast<long long>(frame_count) - 1) * hop + win;
  std::vector<int16> pcm(static_cast<std::size_t>(total));
  for (long long i = 0; i < total; ++i) {
    pcm[static_cast<std::size_t>(i)] = detail::to_pcm(audio.samples[detail::mirror(i - lead, audio.samples.size())]);
  }

  const int ncep = o.include_c0 ? o.num_ceps : o.num_ceps + 1;
  auto fe = detail::make_front_end(o, ncep, nfft);
  mfcc_t** cep = nullptr;
  int32 nframes = 0;
  fe_start_utt(fe.get());
  if (fe_process_utt(fe.get(), pcm.data(), pcm.size(), &cep, &nframes) < 0 || nframes <= 0)
    throw InputError(origin, "MFCC computation failed");
  FeatureMatrix out(frame_count, o.num_ceps);
  const int first = o.include_c0 ? 0 : 1;
  for (std::size_t k = 0; k < frame_count; ++k) {
    // sphinxbase yields floor((total - win) / hop) + 1 = frame_count frames; guard anyway
    const mfcc_t* row = cep[std::min<std::size_t>(k, nframes - 1)];
    for (int c = 0; c < o.num_ceps; ++c) out(k, c) = MFCC2FLOAT(row[c + first]);
  }
  fe_free_2d(cep);
  std::vector<mfcc_t> leftover(ncep);
  int32 rest = 0;
  fe_end_utt(fe.get(), leftover.data(), &rest);
  if (o.cepstral_mean_norm) out.rowwise() -= out.colwise().mean();
  if (!out.allFinite()) throw InputError(origin, "MFCC has non-finite values");
  return out;
}

}  // namespace talkhead
