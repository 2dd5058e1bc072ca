#include "core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace talkhead {
namespace {
std::atomic<bool> g_quiet{false};
thread_local bool t_silent = false;
}  // namespace

void Progress::set_quiet(bool quiet) { g_quiet = quiet; }

Progress::Silence::Silence() : previous_(t_silent) { t_silent = true; }
Progress::Silence::~Silence() { t_silent = previous_; }

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), enabled_(!g_quiet && !t_silent && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() {
  if (enabled_) {
    draw(done_.load());
    std::fputc('\n', stderr);
  }
}

void Progress::tick(std::size_t n) {
  std::size_t done = done_ += n;
  if (!enabled_) return;
  auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  if (now - last_draw_ < std::chrono::milliseconds(100) && done < total_) return;
  last_draw_ = now;
  draw(done);
}

void Progress::set_detail(std::string detail) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  detail_ = std::move(detail);
  draw(done_.load());
}

void Progress::draw(std::size_t done) {
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double frac = total_ ? static_cast<double>(done) / total_ : 1.0;
  double eta = done ? elapsed * (total_ - done) / done : 0.0;
  constexpr int kWidth = 30;
  int filled = static_cast<int>(frac * kWidth);
  std::fprintf(stderr, "\r%s [%-*.*s] %zu/%zu  %.0fs elapsed, ETA %.0fs %s\x1b[K", label_.c_str(), kWidth, filled,
               "##############################", done, total_, elapsed, eta, detail_.c_str());
  std::fflush(stderr);
}

}  // namespace talkhead
