#include "core/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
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
std::mutex g_mutex;

int register_temp(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kMaxOpen; ++i) {
    if (!g_used[i].load()) {
      std::strncpy(g_open[i], path.c_str(), sizeof g_open[i] - 1);
      g_open[i][sizeof g_open[i] - 1] = '\0';
      g_used[i].store(true);
      return i;
    }
  }
  return -1;
}

void unregister_temp(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kMaxOpen; ++i)
    if (g_used[i].load() && path == g_open[i]) g_used[i].store(false);
}

extern "C" void on_fatal_signal(int sig) {
  for (int i = 0; i < kMaxOpen; ++i)
    if (g_used[i].load()) ::unlink(g_open[i]);
  ::_exit(128 + sig);
}

std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  std::ostringstream s;
  s << ".tmp." << ::getpid() << "." << counter++;
  return s.str();
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temp_ = target_;
  temp_ += unique_suffix();
  register_temp(temp_.string());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
  unregister_temp(temp_.string());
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

std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string(), "no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), "read failed");
  return s.str();
}

void install_signal_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    std::signal(SIGINT, on_fatal_signal);
    std::signal(SIGTERM, on_fatal_signal);
  });
}

}  // namespace talkhead
