#include "core/cache.hpp"

#include <cstdlib>
#include <sstream>
#include <system_error>
#include <vector>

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

// An entry is: magic, key, payload size, payload checksum (one per line), then the payload.
// Returns the payload if the framing and checksum hold (and the key, if given, matches).
std::optional<std::string> parse_entry(const std::string& text, std::string* key_out) {
  std::istringstream header(text);
  std::string magic, stored_key, size_line, sum;
  std::getline(header, magic);
  std::getline(header, stored_key);
  std::getline(header, size_line);
  std::getline(header, sum);
  if (!header || magic != kMagic) return std::nullopt;
  const auto body_at = static_cast<std::size_t>(header.tellg());
  std::string body = text.substr(body_at);
  if (size_line != std::to_string(body.size()) || sum != hex64(fnv1a64(body))) return std::nullopt;
  if (key_out) *key_out = stored_key;
  return body;
}

// The file's bytes, or nothing if it is gone or unreadable (another process may delete it).
std::optional<std::string> try_read(const std::filesystem::path& path) {
  try {
    return read_file(path);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

bool is_entry(const std::filesystem::path& p) { return p.extension() == ".entry"; }
}  // namespace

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
  const auto text = try_read(path);
  if (!text) return std::nullopt;
  std::string stored_key;
  auto body = parse_entry(*text, &stored_key);
  if (!body || stored_key != key) {
    std::error_code ec;
    std::filesystem::remove(path, ec);  // torn or tampered: recompute, never use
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

CacheReport Cache::check(bool repair) const {
  CacheReport report;
  std::error_code ec;
  for (const auto& item : std::filesystem::directory_iterator(dir_, ec)) {
    const auto& p = item.path();
    bool bad = false;
    if (is_stray_temporary(p)) {
      ++report.temporaries;
      bad = true;
    } else if (is_entry(p)) {
      std::string key;
      const std::string text = try_read(p).value_or("");
      if (parse_entry(text, &key) && p.filename() == entry_path(key).filename()) {
        ++report.entries;
        report.bytes += text.size();
      } else {
        ++report.damaged;
        bad = true;
      }
    }
    if (bad && repair) std::filesystem::remove(p, ec);
  }
  if (ec) throw InputError(dir_.string(), "cannot list the cache directory: " + ec.message());
  return report;
}

std::size_t Cache::clear() const {
  std::size_t removed = 0;
  std::error_code ec;
  std::vector<std::filesystem::path> doomed;
  for (const auto& item : std::filesystem::directory_iterator(dir_, ec))
    if (is_entry(item.path()) || is_stray_temporary(item.path())) doomed.push_back(item.path());
  if (ec) throw InputError(dir_.string(), "cannot list the cache directory: " + ec.message());
  for (const auto& p : doomed) removed += std::filesystem::remove(p, ec) ? 1 : 0;
  return removed;
}

std::string file_checksum(const std::filesystem::path& path) { return hex64(fnv1a64(read_file(path))); }

}  // namespace talkhead
