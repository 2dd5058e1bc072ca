#include "audio/mfcc.hpp"

#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>

#include "core/error.hpp"

namespace talkhead {
namespace {

struct FeDeleter { void operator()(fe_t* fe) const { fe_free(fe); } };

std::unique_ptr<fe_t, FeDeleter> make_front_end(const MfccOptions& o, int ncep, int nfft) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { err_set_logfp(nullptr); });  // sphinxbase logs to stderr otherwise
  auto f = [](double v) { std::ostringstream s; s.precision(10); s << v; return s.str(); };
  std::string rate = f(o.sample_rate), frate = std::to_string(static_cast<int>(std::lround(1.0 / o.hop_s)));
  std::string wlen = f(o.window_s), nfilt = std::to_string(o.num_filters), lowf = f(o.low_hz), upf = f(o.high_hz);
  std::string nc = std::to_string(ncep), lift = std::to_string(o.lifter), alpha = f(o.pre_emphasis);
  std::string fft = std::to_string(nfft);
  cmd_ln_t* config = cmd_ln_init(nullptr, fe_get_args(), TRUE, "-samprate", rate.c_str(), "-frate", frate.c_str(),
                                 "-wlen", wlen.c_str(), "-nfft", fft.c_str(), "-nfilt", nfilt.c_str(), "-lowerf",
                                 lowf.c_str(), "-upperf", upf.c_str(), "-ncep", nc.c_str(), "-lifter", lift.c_str(),
                                 "-alpha", alpha.c_str(), "-transform", o.transform.c_str(), "-remove_noise", "no",
                                 "-remove_silence", "no", "-dither", "no", nullptr);
  if (!config) throw InputError("options", "sphinxbase rejected the MFCC settings");
  fe_t* fe = fe_init_auto_r(config);
  cmd_ln_free_r(config);  // fe_init_auto_r retains it
  if (!fe) throw InputError("options", "sphinxbase could not initialise the front end with these MFCC settings");
  return std::unique_ptr<fe_t, FeDeleter>(fe);
}

// Mirror index into [0, n): reflects across the ends, so padding follows the signal.
std::size_t mirror(long long i, std::size_t n) {
  long long m = static_cast<long long>(n);
  if (m == 1) return 0;
  long long period = 2 * (m - 1);
  i %= period;
  if (i < 0) i += period;
  return static_cast<std::size_t>(i < m ? i : period - i);
}

}  // namespace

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
  if (transform != "legacy" && transform != "dct" && transform != "htk") bad("transform must be legacy, dct or htk");
}

Mfcc::Mfcc(MfccOptions options) : options_(std::move(options)) { options_.validate(); }

std::size_t Mfcc::frames_for(const Audio& audio) const {
  return static_cast<std::size_t>(std::ceil(audio.duration() / options_.hop_s - 1e-9));
}

std::string Mfcc::settings_key() const {
  const auto& o = options_;
  std::ostringstream s;
  s.precision(10);
  s << "mfcc1:" << o.sample_rate << ':' << o.window_s << ':' << o.hop_s << ':' << o.num_ceps << ':' << o.num_filters
    << ':' << o.low_hz << ':' << o.high_hz << ':' << o.lifter << ':' << o.pre_emphasis << ':' << o.include_c0 << ':'
    << o.cepstral_mean_norm << ':' << o.transform;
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
    double v = audio.samples[mirror(i - lead, audio.samples.size())] * 32767.0;
    pcm[static_cast<std::size_t>(i)] = static_cast<int16>(std::clamp(v, -32768.0, 32767.0));
  }

  const int ncep = o.include_c0 ? o.num_ceps : o.num_ceps + 1;
  auto fe = make_front_end(o, ncep, nfft);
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
