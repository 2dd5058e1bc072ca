#include "core/error.hpp"

#include <cmath>

namespace talkhead {

void require_finite(double x, const std::string& origin, const std::string& what) {
  if (!std::isfinite(x)) throw InputError(origin, "non-finite value (" + std::to_string(x) + ") in " + what);
}

}  // namespace talkhead
