// sphinxbase's front end as the MFCC classes configure it (internal to the audio module).
#pragma once
#include <sphinxbase/fe.h>

#include <algorithm>
#include <cstddef>
#include <memory>

#include "audio/mfcc.hpp"

namespace talkhead::detail {

struct FeDeleter {
  void operator()(fe_t* fe) const { fe_free(fe); }
};
using FrontEndPtr = std::unique_ptr<fe_t, FeDeleter>;

// A front end for `o` giving `ncep` coefficients per frame with an FFT of `nfft` points.
FrontEndPtr make_front_end(const MfccOptions& o, int ncep, int nfft);

// A sample in [-1, 1] as sphinxbase's 16-bit PCM (both MFCC paths must convert alike).
inline short to_pcm(float s) { return static_cast<short>(std::clamp(s * 32767.0, -32768.0, 32767.0)); }

// Mirror index into [0, n): reflects across the ends, so padding follows the signal.
std::size_t mirror(long long i, std::size_t n);

}  // namespace talkhead::detail
