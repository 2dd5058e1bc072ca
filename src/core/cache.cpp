#include "core/cache.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {
namespace {
constexpr const char* kMagic = "talkhead-cache 1";
// Keys are stored on one header line.
std::string one_line(std::string key) {
  for (char& c : key)
    if (c == '\n' || c == '\r') c = ' ';
  return key;
}
}

Cache::Cache(std::filesystem::path dir) : dir_(std::move(dir)) {
  if (dir_.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_))
    throw InputError(dir_.string(), "cannot create the cache directory");
}

std::filesystem::path Cache::default_dir() {
  if (const char* d = std::getenv("TALKHEAD_CACHE"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "talkhead";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "talkhead";
  return std::filesystem::temp_directory_path() / "talkhead-cache";
}

std::filesystem::path Cache::entry_path(const std::string& key) const {
  return dir_ / (hex64(fnv1a64(one_line(key))) + ".entry");
}

std::optional<std::string> Cache::get(const std::string& raw_key) const {
  if (!enabled()) return std::nullopt;
  const std::string key = one_line(raw_key);
  const auto path = entry_path(key);
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  // Header: magic, key, payload size, payload checksum, one per line.
  std::istringstream header(text);
  std::string magic, stored_key, size_line, sum;
  std::getline(header, magic);
  std::getline(header, stored_key);
  std::getline(header, size_line);
  std::getline(header, sum);
  const auto body_at = static_cast<std::size_t>(header.tellg());
  bool ok = header && magic == kMagic && stored_key == key;
  std::string body;
  if (ok) {
    body = text.substr(body_at);
    ok = size_line == std::to_string(body.size()) && sum == hex64(fnv1a64(body));
  }
  if (!ok) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return std::nullopt;
  }
  return body;
}

void Cache::put(const std::string& raw_key, const std::string& bytes) const {
  if (!enabled()) return;
  const std::string key = one_line(raw_key);
  std::string text = std::string(kMagic) + "\n" + key + "\n" + std::to_string(bytes.size()) + "\n" +
                     hex64(fnv1a64(bytes)) + "\n" + bytes;
  write_file_atomic(entry_path(key), text);
}

std::string file_checksum(const std::filesystem::path& path) { return hex64(fnv1a64(read_file(path))); }

}  // namespace talkhead
