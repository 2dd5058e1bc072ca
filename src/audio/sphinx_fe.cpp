#include "audio/sphinx_fe.hpp"

#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/err.h>

#include <cmath>
#include <mutex>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace talkhead::detail {

FrontEndPtr make_front_end(const MfccOptions& o, int ncep, int nfft) {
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
                                 "-remove_silence", "no", "-dither", "no", "-vad_startspeech", "1", "-vad_prespeech", "0", nullptr);
  if (!config) throw InputError("options", "sphinxbase rejected the MFCC settings");
  // Always set: sphinxbase keeps the last warp it parsed and skips an equal one (core/parallel.hpp).
  cmd_ln_set_str_r(config, "-warp_type", "inverse_linear");
  cmd_ln_set_str_r(config, "-warp_params", f(o.frequency_warp).c_str());
  fe_t* fe = nullptr;
  {
    const std::lock_guard hold(sphinx_front_end_lock());
    fe = fe_init_auto_r(config);
  }
  cmd_ln_free_r(config);  // fe_init_auto_r retains it
  if (!fe) throw InputError("options", "sphinxbase could not initialise the front end with these MFCC settings");
  return FrontEndPtr(fe);
}

std::size_t mirror(long long i, std::size_t n) {
  long long m = static_cast<long long>(n);
  if (m == 1) return 0;
  long long period = 2 * (m - 1);
  i %= period;
  if (i < 0) i += period;
  return static_cast<std::size_t>(i < m ? i : period - i);
}

}  // namespace talkhead::detail
