#include "core/parallel.hpp"

#include <mutex>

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

}  // namespace talkhead
