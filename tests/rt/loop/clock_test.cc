#include "rt/loop/clock.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace brake_hil::rt {
namespace {

TEST(FakeClockTest, TimeMovesOnlyWhenTold) {
  FakeClock c(1000, 5'000'000);
  EXPECT_EQ(c.NowNs(), 1000);
  EXPECT_EQ(c.NowNs(), 1000);
  c.AdvanceNs(500);
  EXPECT_EQ(c.NowNs(), 1500);
  c.AdvanceNs(-100);  // monotonic: ignored
  EXPECT_EQ(c.NowNs(), 1500);
  EXPECT_EQ(c.WallUtime(), 5'000'000 + 1);  // 1500 ns -> 1 us
  EXPECT_EQ(c.ThreadCpuNs(), 0);
}

TEST(FakeClockTest, SleepUntilJumpsToAFutureTargetOnly) {
  FakeClock c(10'000);
  c.SleepUntilNs(25'000);
  EXPECT_EQ(c.NowNs(), 25'000);
  c.SleepUntilNs(20'000);  // in the past: returns at once, time unchanged
  EXPECT_EQ(c.NowNs(), 25'000);
  c.set_sleep_overshoot_ns(300);
  c.SleepUntilNs(30'000);
  EXPECT_EQ(c.NowNs(), 30'300);
  EXPECT_EQ(c.sleep_calls(), 3);
  EXPECT_EQ(c.last_sleep_target_ns(), 30'000);
}

TEST(FakeClockTest, ScriptedCpuCost) {
  FakeClock c(0);
  c.ScriptThreadCpu({0, 600}, /*advance_now=*/false);
  EXPECT_EQ(c.ThreadCpuNs(), 0);    // +0
  EXPECT_EQ(c.ThreadCpuNs(), 600);  // +600
  EXPECT_EQ(c.ThreadCpuNs(), 600);  // +0 (cyclic)
  EXPECT_EQ(c.ThreadCpuNs(), 1200);
  EXPECT_EQ(c.NowNs(), 0);
  c.ScriptThreadCpu({100}, /*advance_now=*/true);
  EXPECT_EQ(c.ThreadCpuNs(), 1300);
  EXPECT_EQ(c.NowNs(), 100);
  c.ScriptThreadCpu({}, false);
  EXPECT_EQ(c.ThreadCpuNs(), 1300);
}

// The real clocks, loosely: an absolute sleep never returns early, and thread CPU time grows
// with work done on this thread. The upper bound is generous (a shared 2-core machine).
TEST(MonotonicClockTest, AbsoluteSleepAndThreadCpu) {
  MonotonicClock c;
  const std::int64_t t0 = c.NowNs();
  c.SleepUntilNs(t0 + 2'000'000);
  const std::int64_t t1 = c.NowNs();
  EXPECT_GE(t1 - t0, 2'000'000);
  EXPECT_LT(t1 - t0, 500'000'000);
  const std::int64_t cpu0 = c.ThreadCpuNs();
  volatile double x = 0.0;
  for (int i = 0; i < 5'000'000; ++i) x = x + 1e-9 * i;
  const std::int64_t cpu1 = c.ThreadCpuNs();
  EXPECT_GT(cpu1, cpu0);
  // Wall clock: after 2020-01-01 (1577836800 s) in us.
  EXPECT_GT(c.WallUtime(), 1'577'836'800'000'000);
}

}  // namespace
}  // namespace brake_hil::rt
