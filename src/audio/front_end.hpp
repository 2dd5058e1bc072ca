// sphinxbase's front end as the MFCC classes configure it (internal to the audio module).
#pragma once
#include <sphinxbase/fe.h>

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

// Mirror index into [0, n): reflects across the ends, so padding follows the signal.
std::size_t mirror(long long i, std::size_t n);

}  // namespace talkhead::detail
