// A fixed set of threads that runs one function over the indices 0..n-1 and returns when every
// index is done. The simulator steps its drones on it: each index is one drone, whose work
// touches only that drone's state, so results do not depend on the thread count or the order.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mpcde::sim {

class WorkerPool {
 public:
  // THREADS in all, the caller's included (at least 1: 1 runs everything on the caller).
  explicit WorkerPool(std::size_t threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  std::size_t threads() const { return helpers_.size() + 1; }

  // Calls WORK(i) once for each i in [0, N), spread over the threads; rethrows the first
  // exception any call threw, after all have ended. Not reentrant.
  void run(std::size_t n, const std::function<void(std::size_t)>& work);

 private:
  void help();
  void work_through();

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(std::size_t)>* work_ = nullptr;
  std::size_t count_ = 0, next_ = 0, finished_ = 0;
  uint64_t generation_ = 0;
  int busy_helpers_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace mpcde::sim
