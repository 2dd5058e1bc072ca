#include "core/error.hpp"

#include <cmath>
#include <new>

namespace talkhead {

InputError item_error(const std::string& item, const std::string& doing) {
  try {
    throw;
  } catch (const InputError& e) {
    return e;
  } catch (const std::bad_alloc&) {
    return InputError(item, "out of memory while " + doing);
  } catch (const std::exception& e) {
    return InputError(item, doing + " failed: " + e.what());
  } catch (...) {
    return InputError(item, doing + " failed");
  }
}

void require_finite(double x, const std::string& origin, const std::string& what) {
  if (!std::isfinite(x)) throw InputError(origin, "non-finite value (" + std::to_string(x) + ") in " + what);
}

}  // namespace talkhead
