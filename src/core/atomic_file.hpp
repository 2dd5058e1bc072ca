// Safe writes: every output goes to a temporary file in the target's directory and is
// renamed over the target only on commit(), so a reader never sees half a file.
//
// Guarantees: if commit() is not reached (exception, early return) the temporary is removed
// by the destructor; if the process receives SIGINT, SIGTERM or SIGHUP, install_signal_cleanup()
// makes the handler remove every temporary still open before exiting with 128+signal.
#pragma once
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace talkhead {

class AtomicFile {
 public:
  // Creates the (empty) temporary. Throws InputError naming `target` if it cannot.
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // The temporary path, for writers (such as FFmpeg's muxer) that open files themselves.
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  // Renames the temporary over the target. Throws InputError naming the target on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  int slot_ = -1;  // entry in the signal handler's table of temporaries
  bool committed_ = false;
};

// Writes `contents` to `target` atomically.
void write_file_atomic(const std::filesystem::path& target, const std::string& contents);

// True for a temporary of an AtomicFile (TARGET.tmp.PID.N) whose writing process is no longer
// running: debris of a killed run, safe to delete. A live writer's temporary is not stray.
bool is_stray_temporary(const std::filesystem::path& path);

// Reads a whole file; throws InputError naming it if it cannot be read.
std::string read_file(const std::filesystem::path& path);

// A regular file held open for reading at any offset, later (the same errors as read_file on
// opening): parts of a model read on first use. A file renamed over it meanwhile (as
// write_file_atomic does) leaves these bytes readable; a file cut short in place makes read()
// throw InputError naming it. Reads may run concurrently.
class OpenFile {
 public:
  explicit OpenFile(const std::filesystem::path& path);
  ~OpenFile();
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t size() const { return size_; }
  // `size` bytes from `offset`.
  std::string read(std::uint64_t offset, std::size_t size) const;

 private:
  friend class MappedFile;
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// A regular file mapped read-only (the same errors as read_file): large files such as models
// are parsed where the page cache holds them, without a copy.
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path);
  // The bytes of a file already open (the same file read() reads, whatever its path holds now).
  explicit MappedFile(const OpenFile& file);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view bytes() const { return {static_cast<const char*>(data_), size_}; }

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

// Installs SIGINT/SIGTERM/SIGHUP handlers that delete open temporaries and exit with
// 128 + signal; a signal already ignored (nohup) stays ignored. Idempotent; the talkhead CLI
// calls it first thing in main().
void install_signal_cleanup();

}  // namespace talkhead
