// The one parallel loop (core/parallel.h): every index once, chunks within the grain, worker ids
// in range, the first exception rethrown; the same chunks whatever the thread count.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "core/parallel.h"

namespace hocc {
namespace {

TEST(ParallelFor, VisitsEveryIndexOnceInChunksOfAtMostTheGrain) {
  for (int threads : {1, 2, 3, 0})
    for (size_t n : {size_t(0), size_t(1), size_t(7), size_t(1000)})
      for (size_t grain : {size_t(1), size_t(3), size_t(2048)}) {
        std::vector<std::atomic<int>> seen(n);
        std::atomic<bool> bad_chunk{false}, bad_worker{false};
        const int nt = resolve_threads(threads);
        parallel_for(n, threads, grain, [&](size_t b, size_t e, int w) {
          if (e <= b || e - b > grain || b % grain != 0) bad_chunk = true;
          if (w < 0 || w >= nt) bad_worker = true;
          for (size_t i = b; i < e; ++i) ++seen[i];
        });
        for (size_t i = 0; i < n; ++i)
          ASSERT_EQ(seen[i].load(), 1) << "threads " << threads << " n " << n << " i " << i;
        EXPECT_FALSE(bad_chunk) << "threads " << threads << " n " << n << " grain " << grain;
        EXPECT_FALSE(bad_worker);
      }
}

TEST(ParallelFor, AcceptsABodyWithoutTheWorkerIndex) {
  std::atomic<size_t> sum{0};
  parallel_for(100, 2, 8, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) sum += i;
  });
  EXPECT_EQ(sum.load(), size_t(4950));
}

TEST(ParallelFor, RethrowsTheFirstExceptionAfterTheWorkersStop) {
  for (int threads : {1, 2}) {
    std::atomic<int> calls{0};
    EXPECT_THROW(parallel_for(1000, threads, 1,
                              [&](size_t b, size_t) {
                                ++calls;
                                if (b == 10) throw std::runtime_error("item 10");
                              }),
                 std::runtime_error);
    EXPECT_LT(calls.load(), 1000) << "workers stop taking chunks after an error (threads " << threads << ")";
  }
}

TEST(ParallelFor, ResolvesZeroToHoccThreadsOrTheHardwareThreads) {
  ::unsetenv("HOCC_THREADS");
  EXPECT_EQ(resolve_threads(3), 3);
  const int hw = resolve_threads(0);
  EXPECT_GE(hw, 1);
  ::setenv("HOCC_THREADS", "7", 1);  // a batch job's allocation
  EXPECT_EQ(resolve_threads(0), 7);
  EXPECT_EQ(resolve_threads(3), 3);
  for (const char* bad : {"0", "-2", "7x", "", "1025"}) {
    ::setenv("HOCC_THREADS", bad, 1);
    EXPECT_EQ(resolve_threads(0), hw) << bad;
  }
  ::unsetenv("HOCC_THREADS");
}

}  // namespace
}  // namespace hocc
