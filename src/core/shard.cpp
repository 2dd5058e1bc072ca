#include "core/shard.hpp"

#include <xxhash.h>

#include <charconv>

#include "core/error.hpp"

namespace talkhead {

Shard Shard::parse(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  auto number = [&](std::size_t from, std::size_t to, std::size_t& out) {
    const char* first = text.data() + from;
    const char* last = text.data() + to;
    const auto r = std::from_chars(first, last, out);
    return from < to && r.ec == std::errc() && r.ptr == last;
  };
  if (slash == std::string::npos || !number(0, slash, s.index) || !number(slash + 1, text.size(), s.count) ||
      s.count < 1 || s.count > 100000 || s.index >= s.count)
    throw InputError("--shard", "'" + text + "' is not I/N with 0 <= I < N (e.g. 0/4)");
  return s;
}

bool Shard::holds(const std::string& name) const {
  return count == 1 || XXH3_64bits(name.data(), name.size()) % count == index;
}

}  // namespace talkhead
