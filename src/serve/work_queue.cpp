#include "serve/work_queue.hpp"

namespace talkhead::serve {

WorkQueue::WorkQueue(std::size_t workers, std::size_t capacity) : workers_(workers), capacity_(capacity) {
  for (std::size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
}

WorkQueue::~WorkQueue() { join(); }

void WorkQueue::join() {
  close();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
}

bool WorkQueue::try_submit(std::function<void()> job) {
  {
    std::lock_guard lock(mutex_);
    if (closed_ || jobs_.size() + running_ >= workers_ + capacity_) return false;
    jobs_.push_back(std::move(job));
  }
  ready_.notify_one();
  return true;
}

void WorkQueue::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

std::size_t WorkQueue::pending() const {
  std::lock_guard lock(mutex_);
  return jobs_.size() + running_;
}

void WorkQueue::work() {
  while (true) {
    std::function<void()> job;
    {
      std::unique_lock lock(mutex_);
      ready_.wait(lock, [this] { return closed_ || !jobs_.empty(); });
      if (jobs_.empty()) return;  // closed and drained
      job = std::move(jobs_.front());
      jobs_.pop_front();
      ++running_;
    }
    job();
    std::lock_guard lock(mutex_);
    --running_;
  }
}

}  // namespace talkhead::serve
