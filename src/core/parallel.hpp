// Coordination of the two thread pools talkhead runs on: OpenMP (our loops over sentences,
// frames, states) and OpenBLAS (inside large matrix products).
//
// Why: an OpenBLAS call made from inside an OpenMP parallel loop starts its own threads, which
// then compete with the loop's for the same cores (measured: AAM build 25.5 s instead of
// 6.6 s on 2 cores). A SerialBlas guard makes BLAS single-threaded for its scope, so the
// outer loop owns the cores; outside any guard, BLAS uses all cores for one large product.
#pragma once
#include <mutex>
#include <Eigen/Core>
#include <exception>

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

enum class Schedule { fixed, dynamic };  // OpenMP's static (cheap, even items) or dynamic

// body(i) for every i in [0, n) on the OpenMP threads. No exception leaves the parallel region
// (one that did would call std::terminate): the one of the lowest index is rethrown after it,
// whatever the thread count.
template <Schedule S = Schedule::fixed, class Body>
void parallel_for(Eigen::Index n, Body&& body) {
  std::exception_ptr first;
  Eigen::Index first_index = n;
  auto run = [&](Eigen::Index i) {
    try {
      body(i);
    } catch (...) {
#pragma omp critical(talkhead_parallel_for)
      if (i < first_index) {
        first_index = i;
        first = std::current_exception();
      }
    }
  };
  if constexpr (S == Schedule::fixed) {
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) run(i);
  } else {
#pragma omp parallel for schedule(dynamic)
    for (Eigen::Index i = 0; i < n; ++i) run(i);
  }
  if (first) std::rethrow_exception(first);
}

// A'B for tall A and B (same row count), identical for any number of BLAS or OpenMP threads:
// a threaded BLAS partitions the product differently for each thread count and rounds
// differently with it (measured: ridge baselines differed with OPENBLAS_NUM_THREADS 1 vs 2).
// Rows are summed in fixed blocks, the blocks in parallel with serial BLAS, then added in
// block order. Requires A.rows() == B.rows().
Eigen::MatrixXd transpose_product(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

// sphinxbase keeps the frequency warp of the front end it is building in process-wide globals
// (fe_warp_inverse_linear.c, read while the filterbank is made): every sphinxbase front end
// (audio's MFCC, phonetics' decoders) is built holding this lock, with its warp set
// explicitly (1 for none), so that a warp never reaches another front end.
std::mutex& sphinx_front_end_lock();

}  // namespace talkhead
