#include "mpcde/sim/worker_pool.hpp"

#include <algorithm>
#include <utility>

namespace mpcde::sim {

WorkerPool::WorkerPool(std::size_t threads) {
  for (std::size_t t = 1; t < std::max<std::size_t>(threads, 1); ++t) helpers_.emplace_back([this] { help(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

// Takes indices until none is left; the lock is held on entry and exit.
void WorkerPool::work_through() {
  while (next_ < count_) {
    const std::size_t i = next_++;
    mutex_.unlock();
    std::exception_ptr error;
    try {
      (*work_)(i);
    } catch (...) {
      error = std::current_exception();
    }
    mutex_.lock();
    if (error && !error_) error_ = error;
    ++finished_;
  }
}

void WorkerPool::help() {
  uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
    if (stopping_) return;
    seen = generation_;
    ++busy_helpers_;
    work_through();
    --busy_helpers_;
    done_.notify_all();
  }
}

void WorkerPool::run(std::size_t n, const std::function<void(std::size_t)>& work) {
  if (helpers_.empty() || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) work(i);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  work_ = &work;
  count_ = n;
  next_ = finished_ = 0;
  error_ = nullptr;
  ++generation_;
  start_.notify_all();
  work_through();
  // Every index done, and no helper still inside this round (it would read work_ after return).
  done_.wait(lock, [&] { return finished_ == count_ && busy_helpers_ == 0; });
  work_ = nullptr;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

}  // namespace mpcde::sim
