#include "mpcde/sim/worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

using mpcde::sim::WorkerPool;

TEST(WorkerPool, RunsEveryIndexOnceRoundAfterRound) {
  for (std::size_t threads : {1, 2, 5}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (std::size_t n : {0, 1, 3, 7, 64}) {
      for (int round = 0; round < 50; ++round) {
        std::vector<std::atomic<int>> calls(n);
        pool.run(n, [&](std::size_t i) { ++calls[i]; });
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(calls[i], 1) << threads << " threads, " << n << " indices";
      }
    }
  }
}

TEST(WorkerPool, RethrowsAWorkersExceptionAfterEveryIndexHasRun) {
  WorkerPool pool(3);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.run(10,
                        [&](std::size_t i) {
                          ++ran;
                          if (i == 4) throw std::runtime_error("index 4");
                        }),
               std::runtime_error);
  EXPECT_EQ(ran, 10);
  // The pool still works after.
  ran = 0;
  pool.run(6, [&](std::size_t) { ++ran; });
  EXPECT_EQ(ran, 6);
}

TEST(WorkerPool, ZeroThreadsMeansTheCallerAlone) {
  WorkerPool pool(0);
  EXPECT_EQ(pool.threads(), 1u);
  int sum = 0;  // no atomics needed: one thread
  pool.run(4, [&](std::size_t i) { sum += int(i); });
  EXPECT_EQ(sum, 6);
}
