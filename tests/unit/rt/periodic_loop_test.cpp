#include "focrt/rt/periodic_loop.hpp"

#include <gtest/gtest.h>

#include <ctime>
#include <vector>

#include "focrt/rt/alloc_guard.hpp"

namespace focrt::rt {
namespace {

constexpr std::int64_t kMs = 1'000'000;

void sleep_ns(std::int64_t ns) {
  const timespec ts = to_timespec(ns);
  nanosleep(&ts, nullptr);
}

TEST(PeriodicLoop, ReleaseArithmeticSkipsToTheFirstGridPointAfterAnOverrun) {
  PeriodicLoop loop(10 * kMs);
  StopFlag stop;
  loop.start(now_ns() - 100 * kMs);  // first release in the past: wait() returns at once
  const auto c = loop.wait(stop);
  ASSERT_TRUE(c.has_value());
  const std::int64_t r = c->release_ns;
  loop.finish_at(r + 35 * kMs);  // ran over the releases at r+10, r+20 and r+30
  EXPECT_EQ(loop.counters().overruns, 1u);
  EXPECT_EQ(loop.counters().missed_periods, 3u);
  EXPECT_EQ(loop.next_release_ns(), r + 40 * kMs);
}

TEST(PeriodicLoop, WorkEndingJustBeforeTheNextReleaseIsNotAnOverrun) {
  PeriodicLoop loop(10 * kMs);
  StopFlag stop;
  loop.start(now_ns() - 100 * kMs);
  const auto c = loop.wait(stop);
  ASSERT_TRUE(c.has_value());
  loop.finish_at(c->release_ns + 10 * kMs - 1);
  EXPECT_EQ(loop.counters().overruns, 0u);
  EXPECT_EQ(loop.next_release_ns(), c->release_ns + 10 * kMs);
}

TEST(PeriodicLoop, SleepingBodyIsCountedAsOverrunAndNoCatchUpBurstFollows) {
  constexpr std::int64_t kPeriod = 5 * kMs;
  PeriodicLoop loop(kPeriod);
  StopFlag stop;
  std::vector<std::int64_t> wakes;
  wakes.reserve(64);
  std::vector<std::int64_t> releases;
  releases.reserve(64);
  std::vector<std::int64_t> ends;
  ends.reserve(64);
  loop.run(
      [&](const CycleInfo& c) {
        wakes.push_back(c.wake_ns);
        releases.push_back(c.release_ns);
        if (c.cycle == 3) sleep_ns(3 * kPeriod + kPeriod / 2);  // 3.5 periods of work
        ends.push_back(now_ns());
        return c.cycle < 12;
      },
      stop);
  ASSERT_EQ(wakes.size(), 13u);
  EXPECT_GE(loop.counters().overruns, 1u);
  EXPECT_GE(loop.counters().missed_periods, 3u);
  // Every cycle that ran plus every grid point skipped accounts for the whole span of the grid.
  // (Up to the next release: the last cycle may itself have overrun on a loaded machine.)
  EXPECT_EQ(loop.counters().cycles + loop.counters().missed_periods,
            static_cast<std::uint64_t>((loop.next_release_ns() - releases.front()) / kPeriod));
  // After the overrun the next cycle starts on a future grid point, not immediately; cycles never bunch.
  for (std::size_t i = 1; i < releases.size(); ++i) {
    EXPECT_GE(releases[i] - releases[i - 1], kPeriod) << i;
    EXPECT_EQ((releases[i] - releases[0]) % kPeriod, 0) << i;
  }
  EXPECT_GE(releases[4] - releases[3], 4 * kPeriod);
  // No catch-up: every cycle is released after the previous one ended, and none wakes before its release.
  for (std::size_t i = 1; i < releases.size(); ++i) {
    EXPECT_GT(releases[i], ends[i - 1]) << i;
    EXPECT_GE(wakes[i], releases[i]) << i;
  }
}

TEST(PeriodicLoop, RunStopsWhenTheStopFlagIsRequested) {
  PeriodicLoop loop(1 * kMs);
  StopFlag stop;
  int cycles = 0;
  loop.run(
      [&](const CycleInfo&) {
        if (++cycles == 5) stop.request();
      },
      stop);
  EXPECT_EQ(cycles, 5);
}

TEST(PeriodicLoop, CyclesAllocateNothing) {
  PeriodicLoop loop(1 * kMs);
  StopFlag stop;
  AllocationGuard guard;
  loop.run([&](const CycleInfo& c) { return c.cycle < 50; }, stop);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(loop.counters().cycles, 51u);
}

}  // namespace
}  // namespace focrt::rt
