// On-disk cache of derived data (features, labels, fits), keyed by the content it derives
// from and the settings that made it.
//
// Contract: get() returns the bytes put() stored under the same key, or nothing — for a
// missing entry, or one whose checksum or size does not match (a torn or tampered file is
// deleted and recomputed, never used). put() writes atomically, so an interrupted run leaves
// only whole entries. A Cache with an empty directory is disabled: get() always misses and
// put() does nothing. Safe to use from several threads and processes at once.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace talkhead {

// What check() found in a cache directory.
struct CacheReport {
  std::size_t entries = 0;      // whole entries whose size and checksum match
  std::size_t bytes = 0;        // their total size on disk
  std::size_t damaged = 0;      // entries that get() would reject (torn, tampered, misnamed)
  std::size_t temporaries = 0;  // leftover temporaries of writers that are no longer running
};

class Cache {
 public:
  Cache() = default;
  explicit Cache(std::filesystem::path dir);
  // $TALKHEAD_CACHE, else $XDG_CACHE_HOME/talkhead, else ~/.cache/talkhead.
  static std::filesystem::path default_dir();

  bool enabled() const { return !dir_.empty(); }
  const std::filesystem::path& dir() const { return dir_; }
  std::optional<std::string> get(const std::string& key) const;
  void put(const std::string& key, const std::string& bytes) const;
  // Reads every entry without knowing its key. With `repair`, damaged entries and stray
  // temporaries are deleted (get() would delete a damaged entry too, on its next miss).
  // Requires: enabled().
  CacheReport check(bool repair = false) const;
  // Deletes every entry and stray temporary; returns how many files were removed.
  std::size_t clear() const;

 private:
  std::filesystem::path entry_path(const std::string& key) const;
  std::filesystem::path dir_;
};

// Checksum of a file's bytes (FNV-1a 64), as hex: the content part of cache keys.
std::string file_checksum(const std::filesystem::path& path);

}  // namespace talkhead
