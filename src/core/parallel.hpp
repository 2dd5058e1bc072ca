// Coordination of the two thread pools talkhead runs on: OpenMP (our loops over sentences,
// frames, states) and OpenBLAS (inside large matrix products).
//
// Why: an OpenBLAS call made from inside an OpenMP parallel loop starts its own threads, which
// then compete with the loop's for the same cores (measured: AAM build 25.5 s instead of
// 6.6 s on 2 cores). A SerialBlas guard makes BLAS single-threaded for its scope, so the
// outer loop owns the cores; outside any guard, BLAS uses all cores for one large product.
#pragma once

namespace talkhead {

class SerialBlas {
 public:
  SerialBlas();
  ~SerialBlas();
  SerialBlas(const SerialBlas&) = delete;
  SerialBlas& operator=(const SerialBlas&) = delete;

 private:
  int previous_;
};

}  // namespace talkhead
