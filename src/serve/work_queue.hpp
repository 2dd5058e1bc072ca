// A fixed pool of worker threads behind a bounded queue: the server's requests that do real
// work run here, so a burst of clients waits in line (up to the bound) instead of
// oversubscribing the cores, and a request beyond the bound is refused at once (503).
//
// Contract: try_submit() never blocks: it returns false when `workers + capacity` jobs are
// already waiting or running, or the queue is closed. (Counting running and waiting together
// makes the answer independent of whether an idle worker has taken the previous job yet.) Jobs run in submission order on `workers` threads; a job
// must not throw (the server's catch everything). close() refuses new jobs; join() and the
// destructor close, let the jobs already queued run, and join the threads.
#pragma once
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace talkhead::serve {

class WorkQueue {
 public:
  WorkQueue(std::size_t workers, std::size_t capacity);
  ~WorkQueue();
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;

  bool try_submit(std::function<void()> job);
  void close();
  // close(), then waits for every job taken to end. Idempotent; not from a job.
  void join();
  // Jobs waiting and running.
  std::size_t pending() const;

 private:
  void work();

  const std::size_t workers_;
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> jobs_;
  std::size_t running_ = 0;
  bool closed_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace talkhead::serve
