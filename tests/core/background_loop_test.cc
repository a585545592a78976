// BackgroundLoop: finished, every task runs exactly once whoever takes it (the idle-priority
// thread or the finishing ones); abandoned, no task begins after the call and the running one
// is waited for; a task's exception comes back from Finish.
#include "nauplius/core/background_loop.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace nauplius::core {
namespace {

TEST(BackgroundLoopTest, FinishedEveryTaskRunsOnce) {
  for (int threads : {1, 2, 5}) {
    std::vector<int> hits(500, 0);
    BackgroundLoop loop(static_cast<int>(hits.size()), [&](int i) { hits[i] += 1; });
    loop.Finish(threads);
    for (int h : hits) ASSERT_EQ(h, 1) << threads;
  }
}

TEST(BackgroundLoopTest, AbandonedNoTaskBeginsAfterwards) {
  std::atomic<int> begun{0}, ended{0};
  {
    BackgroundLoop loop(1000, [&](int) {
      ++begun;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      ++ended;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    loop.Abandon();
    const int at_abandon = begun.load();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_EQ(begun.load(), at_abandon);    // nothing began after Abandon returned
    EXPECT_EQ(begun.load(), ended.load());  // the running task was waited for
  }
  EXPECT_LT(begun.load(), 1000);
}

TEST(BackgroundLoopTest, AnExceptionInATaskComesBackFromFinish) {
  BackgroundLoop loop(100, [](int i) {
    if (i == 37) throw std::runtime_error("task 37 failed");
  });
  EXPECT_THROW(loop.Finish(2), std::runtime_error);
}

TEST(BackgroundLoopTest, DestroyedUnfinishedItAbandons) {
  std::atomic<int> ended{0};
  {
    BackgroundLoop loop(1000, [&](int) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ++ended;
    });
  }
  EXPECT_LT(ended.load(), 1000);
}

}  // namespace
}  // namespace nauplius::core
