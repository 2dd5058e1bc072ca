#include "core/parallel.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <vector>

extern "C" {
void openblas_set_num_threads(int);
int openblas_get_num_threads(void);
}

namespace talkhead {
namespace {
std::mutex mutex;
int depth = 0;
int saved = 1;
}  // namespace

// Guards nest (a parallel stage may call another): only the outermost restores.
SerialBlas::SerialBlas() : previous_(0) {
  std::lock_guard lock(mutex);
  if (depth++ == 0) {
    saved = openblas_get_num_threads();
    openblas_set_num_threads(1);
  }
}

SerialBlas::~SerialBlas() {
  std::lock_guard lock(mutex);
  if (--depth == 0) openblas_set_num_threads(saved);
}

Eigen::MatrixXd transpose_product(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  if (A.rows() != B.rows()) throw std::invalid_argument("transpose_product: row counts differ");
  constexpr Eigen::Index kBlock = 2048;  // fixed, so the summation order never changes
  const Eigen::Index blocks = (A.rows() + kBlock - 1) / kBlock;
  std::vector<Eigen::MatrixXd> parts(blocks);
  SerialBlas serial;
  parallel_for<Schedule::dynamic>(blocks, [&](Eigen::Index b) {
    const Eigen::Index first = b * kBlock, rows = std::min(kBlock, A.rows() - first);
    parts[b].noalias() = A.middleRows(first, rows).transpose() * B.middleRows(first, rows);
  });
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(A.cols(), B.cols());
  for (const auto& p : parts) out += p;
  return out;
}

std::mutex& sphinx_front_end_lock() {
  static std::mutex lock;
  return lock;
}

}  // namespace talkhead
