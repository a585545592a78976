// The run's stop token (core/stop_token.h; docs/guarantees.md, "Deadlines"): deadlines,
// cancellation shared by every copy, an external flag, and child tokens that stop with their
// parent but not the other way round. Deadlines are tested with margins of 50× so a loaded
// machine cannot turn them around.
#include "nauplius/core/stop_token.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

namespace nauplius::core {
namespace {

using namespace std::chrono_literals;

TEST(StopTokenTest, TheDefaultTokenNeverStops) {
  const StopToken never;
  EXPECT_FALSE(never.active());
  EXPECT_FALSE(never.stop_requested());
  EXPECT_STREQ(never.reason(), "");
  EXPECT_TRUE(std::isinf(never.seconds_left()));
  never.Cancel();  // nothing shares it: nothing to cancel
  EXPECT_FALSE(never.stop_requested());
}

TEST(StopTokenTest, ZeroInfiniteAndHugeDeadlinesMeanNever) {
  for (double seconds : {0.0, -1.0, std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN(), 1e300}) {
    const StopToken token = StopToken::After(seconds);
    EXPECT_TRUE(token.active());
    EXPECT_FALSE(token.stop_requested()) << seconds;
    EXPECT_TRUE(std::isinf(token.seconds_left())) << seconds;
  }
}

TEST(StopTokenTest, ADeadlinePassesAndSaysSo) {
  const StopToken token = StopToken::After(0.02);
  const StopToken later = StopToken::After(1000.0);
  EXPECT_GT(later.seconds_left(), 900.0);
  EXPECT_LE(later.seconds_left(), 1000.0);
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(token.stop_requested());
  EXPECT_STREQ(token.reason(), "deadline");
  EXPECT_EQ(token.seconds_left(), 0.0);
  EXPECT_FALSE(later.stop_requested());
}

TEST(StopTokenTest, CancellingOneCopyStopsEveryCopy) {
  const StopToken token = StopToken::After(0.0);
  const StopToken copy = token;  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_FALSE(token.stop_requested());
  copy.Cancel();
  EXPECT_TRUE(token.stop_requested());
  EXPECT_STREQ(token.reason(), "cancelled");
  EXPECT_EQ(token.seconds_left(), 0.0);
}

TEST(StopTokenTest, AnExternalFlagCancelsFromAnotherThread) {
  std::atomic<bool> flag{false};
  const StopToken token = StopToken::After(1000.0, &flag);
  EXPECT_FALSE(token.stop_requested());
  std::thread([&] { flag = true; }).join();
  EXPECT_TRUE(token.stop_requested());
  EXPECT_STREQ(token.reason(), "cancelled");
}

TEST(StopTokenTest, AChildStopsWithItsParentButNotTheOtherWayRound) {
  const StopToken parent = StopToken::After(1000.0);
  const StopToken child = parent.WithDeadline(0.02);
  EXPECT_LE(child.seconds_left(), 0.02);
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(child.stop_requested());
  EXPECT_STREQ(child.reason(), "deadline");
  EXPECT_FALSE(parent.stop_requested());  // the child's deadline is its own

  const StopToken second = parent.WithDeadline(1000.0);
  second.Cancel();
  EXPECT_FALSE(parent.stop_requested());  // cancelling a child leaves the parent running
  const StopToken third = parent.WithDeadline(0.0);
  EXPECT_GT(third.seconds_left(), 900.0);  // the parent's deadline bounds the child's
  parent.Cancel();
  EXPECT_TRUE(third.stop_requested());
  EXPECT_STREQ(third.reason(), "cancelled");

  const StopToken of_never = StopToken().WithDeadline(0.0);  // a child of the default token
  EXPECT_FALSE(of_never.stop_requested());
  of_never.Cancel();
  EXPECT_TRUE(of_never.stop_requested());
}

}  // namespace
}  // namespace nauplius::core
