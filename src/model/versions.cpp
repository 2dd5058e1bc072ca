#include "model/versions.hpp"

#include <Eigen/Core>
#include <dlib/revision.h>

extern "C" {
#include <libavcodec/version.h>
#include <libavformat/version.h>
#include <libswresample/version.h>
#include <libswscale/version.h>
char* openblas_get_config(void);
}

namespace talkhead {

std::map<std::string, std::string> library_versions() {
  auto dotted = [](int a, int b, int c) {
    return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
  };
  std::string target;
#if defined(__AVX512F__)
  target = "avx512f";
#elif defined(__AVX2__)
  target = "avx2";
#elif defined(__AVX__)
  target = "avx";
#else
  target = "sse2";
#endif
#if defined(__FMA__)
  target += "+fma";
#endif
  return {
      {"talkhead", TALKHEAD_VERSION},
      {"compiler", __VERSION__},
      {"target", target},
      {"eigen", dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"openblas", openblas_get_config()},
      {"ffmpeg", std::string(LIBAVCODEC_IDENT) + " " + LIBAVFORMAT_IDENT + " " + LIBSWSCALE_IDENT + " " +
                     LIBSWRESAMPLE_IDENT},
      {"dlib", dotted(DLIB_MAJOR_VERSION, DLIB_MINOR_VERSION, 0)},
  };
}

}  // namespace talkhead
