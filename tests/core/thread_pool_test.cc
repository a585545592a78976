// ParallelFor: every index runs exactly once whatever the thread count (in contiguous
// chunks too), results land in
// caller-owned slots, and an exception thrown in a task comes back to the caller (it used to
// escape its std::thread and call std::terminate).
#include "nauplius/core/thread_pool.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <utility>
#include <vector>

namespace nauplius::core {
namespace {

TEST(ThreadPoolTest, EveryIndexRunsOnceForAnyThreadCount) {
  for (int threads : {1, 2, 7}) {
    std::vector<int> hits(1000, 0);
    ParallelFor(static_cast<int>(hits.size()), threads, [&](int i) { hits[i] += 1; });
    for (int h : hits) ASSERT_EQ(h, 1) << threads;
  }
}

TEST(ThreadPoolTest, ChunksCoverEveryIndexOnceInContiguousRanges) {
  // Counts below, at and above the thread count; no items gives no chunk.
  for (int count : {0, 1, 3, 7, 100}) {
    for (int threads : {1, 2, 7}) {
      const int chunks = ChunkCount(count, threads);
      EXPECT_EQ(chunks, std::min(count, threads)) << count << " " << threads;
      std::vector<int> owner(count, -1);
      std::vector<std::pair<int, int>> ranges(chunks, {-1, -1});
      ParallelForChunks(count, threads, [&](int c, int begin, int end) {
        ranges[c] = {begin, end};
        for (int k = begin; k < end; ++k) owner[k] = c;
      });
      int next = 0;  // ranges in chunk order, each starting where the one before ended
      for (int c = 0; c < chunks; ++c) {
        EXPECT_EQ(ranges[c].first, next) << count << " " << threads << " chunk " << c;
        EXPECT_GT(ranges[c].second, ranges[c].first);
        next = ranges[c].second;
      }
      EXPECT_EQ(next, count);
      for (int k = 0; k < count; ++k) EXPECT_GE(owner[k], 0) << k;
    }
  }
}

TEST(ThreadPoolTest, AnExceptionInATaskReachesTheCaller) {
  std::atomic<int> started{0};
  EXPECT_THROW(ParallelFor(200, 2,
                           [&](int i) {
                             ++started;
                             if (i == 17) throw std::runtime_error("task 17 failed");
                           }),
               std::runtime_error);
  // The pool is still usable afterwards.
  std::vector<int> hits(50, 0);
  ParallelFor(50, 2, [&](int i) { hits[i] = i; });
  for (int i = 0; i < 50; ++i) EXPECT_EQ(hits[i], i);
}

TEST(ThreadPoolTest, NestedLoopsDoNotDeadlock) {
  std::vector<int> sums(8, 0);
  ParallelFor(8, 2, [&](int i) {
    std::vector<int> inner(16, 0);
    ParallelFor(16, 2, [&](int j) { inner[j] = j; });
    for (int v : inner) sums[i] += v;
  });
  for (int s : sums) EXPECT_EQ(s, 120);
}

TEST(ThreadPoolTest, StopPreventsFurtherTasks) {
  std::atomic<int> ran{0};
  ParallelFor(
      100000, 2, [&](int) { ++ran; }, [&] { return ran.load() >= 10; });
  // The stop is asked before every task: once it holds, each of the 2 threads finishes at most
  // the task it already took.
  EXPECT_GE(ran.load(), 10);
  EXPECT_LE(ran.load(), 10 + 2);
}

}  // namespace
}  // namespace nauplius::core
