#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <random>
#include <sstream>

#include "core/error.hpp"

namespace talkhead {
namespace {

// Fixed table of open temporaries, readable from a signal handler without allocation.
constexpr int kMaxOpen = 256;
char g_open[kMaxOpen][4096];
std::atomic<bool> g_used[kMaxOpen];
std::mutex g_mutex;  // taken only with the exit signals blocked
// A temporary is created and entered in the table as one step that the handler waits for, so
// no temporary can appear on disk after the handler has swept the table.
std::atomic<bool> g_exiting{false};
std::atomic<int> g_creating{0};

// The signals that end a run: Ctrl-C, kill, and a closed terminal.
constexpr int kExitSignals[] = {SIGINT, SIGTERM, SIGHUP};

sigset_t exit_signal_set() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : kExitSignals) sigaddset(&set, sig);
  return set;
}

// Blocks the exit signals in this thread while alive: the handler then runs on another thread
// and can wait for this one's creation to finish.
class BlockExitSignals {
 public:
  BlockExitSignals() {
    const sigset_t set = exit_signal_set();
    pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~BlockExitSignals() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }

 private:
  sigset_t old_;
};

// Creates the temporary and registers it; returns the slot. Throws InputError on failure.
int create_temp(const std::filesystem::path& target, const std::string& path) {
  BlockExitSignals blocked;
  g_creating.fetch_add(1);
  if (g_exiting.load()) {
    g_creating.fetch_sub(1);
    for (;;) ::pause();  // the process is exiting; _exit ends this thread
  }
  std::lock_guard<std::mutex> lock(g_mutex);
  const int fd = ::open(path.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666);
  const int err = errno;
  int slot = -1;
  if (fd >= 0) {
    ::close(fd);
    for (int i = 0; i < kMaxOpen && slot < 0; ++i) {
      if (g_used[i].load()) continue;
      std::strncpy(g_open[i], path.c_str(), sizeof g_open[i] - 1);
      g_open[i][sizeof g_open[i] - 1] = '\0';
      g_used[i].store(true);
      slot = i;
    }
  }
  g_creating.fetch_sub(1);
  if (fd < 0) throw InputError(target.string(), std::string("cannot open for writing: ") + std::strerror(err));
  return slot;
}

// No lock: the slot belongs to its AtomicFile, and a lock held here could be held by the
// thread the signal handler interrupts, which a thread in create_temp would then wait for.
void unregister_temp(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}

extern "C" void on_fatal_signal(int sig) {
  g_exiting.store(true);
  while (g_creating.load() > 0) {
  }  // another thread is between open() and registration; it takes microseconds
  for (int i = 0; i < kMaxOpen; ++i)
    if (g_used[i].load()) ::unlink(g_open[i]);
  ::_exit(128 + sig);
}

constexpr const char* kTempMark = ".tmp.";

std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  std::ostringstream s;
  s << kTempMark << ::getpid() << "." << counter++;
  return s.str();
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temp_ = target_;
  temp_ += unique_suffix();
  slot_ = create_temp(target_, temp_.string());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
  unregister_temp(slot_);
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) throw InputError(target_.string(), "cannot write: " + ec.message());
  committed_ = true;
}

void write_file_atomic(const std::filesystem::path& target, const std::string& contents) {
  AtomicFile file(target);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    if (!out) throw InputError(target.string(), "cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw InputError(target.string(), "write failed (disk full?)");
  }
  file.commit();
}

bool is_stray_temporary(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  const auto at = name.rfind(kTempMark);
  if (at == std::string::npos) return false;
  char* end = nullptr;
  const long pid = std::strtol(name.c_str() + at + std::strlen(kTempMark), &end, 10);
  if (pid <= 0 || *end != '.') return false;
  // kill(pid, 0) probes without signalling; EPERM means it exists but belongs to another user.
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM;
}

std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string(), "no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path.string(), "cannot open for reading");
  // One read into a string of the file's size: a stream copy would grow and copy it twice.
  const std::streamoff size = in.tellg();
  if (size < 0) {  // a pipe or device: read it as a stream
    in.clear();
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw InputError(path.string(), "read failed");
    return s.str();
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(bytes.data(), size);
  if (in.gcount() != size) throw InputError(path.string(), "read failed (the file changed while it was read?)");
  return bytes;
}

OpenFile::OpenFile(const std::filesystem::path& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string(), "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string(), "is not a regular file");
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path.string(), "cannot open for reading");
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    ::close(fd_);
    throw InputError(path.string(), "cannot tell its size");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
}

OpenFile::~OpenFile() { ::close(fd_); }

std::string OpenFile::read(std::uint64_t offset, std::size_t size) const {
  std::string bytes(size, '\0');
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(fd_, bytes.data() + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw InputError(path_.string(), "read failed (the file was cut short since it was opened?)");
    done += static_cast<std::size_t>(n);
  }
  return bytes;
}

MappedFile::MappedFile(const std::filesystem::path& path) : MappedFile(OpenFile(path)) {}

MappedFile::MappedFile(const OpenFile& file) {
  size_ = static_cast<std::size_t>(file.size_);
  if (size_ > 0) {
    data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, file.fd_, 0);
    if (data_ == MAP_FAILED) {
      data_ = nullptr;
      throw InputError(file.path_.string(), "cannot be mapped for reading");
    }
  }
}

MappedFile::~MappedFile() {
  if (data_) ::munmap(data_, size_);
}

void install_signal_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction action {};
    action.sa_handler = on_fatal_signal;
    action.sa_mask = exit_signal_set();  // one sweep, not one interrupted by another signal
    for (int sig : kExitSignals) {
      // An ignored signal stays ignored (nohup, background jobs of a non-interactive shell).
      struct sigaction current {};
      if (sigaction(sig, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
      sigaction(sig, &action, nullptr);
    }
  });
}

}  // namespace talkhead
