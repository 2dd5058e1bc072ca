// Progress reporting for long loops: a bar with rate and ETA on stderr when stderr is a
// terminal; nothing at all when it is not, or when quiet. Thread-safe: tick() may be called
// from any worker.
#pragma once
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace talkhead {

class Progress {
 public:
  Progress(std::string label, std::size_t total);
  ~Progress();
  void tick(std::size_t n = 1);
  // Text drawn after the bar (what is running now), until set again.
  void set_detail(std::string detail);
  // Global switch for --quiet.
  static void set_quiet(bool quiet);
  // While one lives, bars made on this thread draw nothing (a task graph's tasks run under
  // one bar of the graph's).
  class Silence {
   public:
    Silence();
    ~Silence();
    Silence(const Silence&) = delete;
    Silence& operator=(const Silence&) = delete;

   private:
    bool previous_;
  };

 private:
  void draw(std::size_t done);
  std::string label_;
  std::string detail_;  // under mutex_
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  bool enabled_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace talkhead
