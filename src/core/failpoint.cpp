#include "core/failpoint.hpp"

#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

namespace talkhead {

void failpoint(const char* name) {
  static const std::string armed = [] {
    const char* v = std::getenv("TALKHEAD_FAILPOINT");
    return std::string(v ? v : "");
  }();
  if (armed.empty()) return;
  if (armed == name) throw std::runtime_error(std::string("injected failure at ") + name);
  if (armed == std::string(name) + ":oom") throw std::bad_alloc();
}

}  // namespace talkhead
