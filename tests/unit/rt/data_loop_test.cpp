#include "focrt/rt/data_loop.hpp"

#include <gtest/gtest.h>

#include <ctime>

namespace focrt::rt {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// A waiter driven by a script: data arrives every `gap_ns` except during [silence_from, silence_to) cycles.
class ScriptedWaiter {
 public:
  explicit ScriptedWaiter(std::int64_t gap_ns) : gap_ns_(gap_ns), next_ns_(now_ns() + gap_ns) {}
  bool wait_for_ns(std::int64_t timeout_ns) {
    const std::int64_t now = now_ns();
    if (silent_ && now < silent_until_ns_) {
      const std::int64_t until = std::min(now + timeout_ns, silent_until_ns_);
      const timespec ts = to_timespec(until);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      if (now_ns() < silent_until_ns_) return false;
      silent_ = false;
      next_ns_ = now_ns();
    }
    if (next_ns_ > now + timeout_ns) {
      const timespec ts = to_timespec(now + timeout_ns);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      return false;
    }
    const timespec ts = to_timespec(next_ns_);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    next_ns_ += gap_ns_;
    return true;
  }
  void go_silent_for(std::int64_t ns) {
    silent_ = true;
    silent_until_ns_ = now_ns() + ns;
  }

 private:
  std::int64_t gap_ns_;
  std::int64_t next_ns_;
  bool silent_ = false;
  std::int64_t silent_until_ns_ = 0;
};
static_assert(Waiter<ScriptedWaiter>);

TEST(DataTriggeredLoop, SilenceLongerThanTheDeadlineCountsOneMissPerDeadline) {
  ScriptedWaiter waiter(1 * kMs);
  DataTriggeredLoop loop(/*deadline_ns=*/30 * kMs, /*budget_ns=*/20 * kMs);
  StopFlag stop;
  int timeouts = 0;
  loop.run(
      waiter,
      [&](const DataCycleInfo& c) {
        if (c.cycle == 5) waiter.go_silent_for(105 * kMs);  // 3.5 deadlines without data
        return c.cycle < 10;
      },
      [&](const DataCycleInfo& c) {
        EXPECT_TRUE(c.timed_out);
        ++timeouts;
      },
      stop);
  EXPECT_EQ(loop.counters().deadline_misses, 3u);
  EXPECT_EQ(timeouts, 3);
  EXPECT_EQ(loop.counters().cycles, 11u);
}

TEST(DataTriggeredLoop, WorkLongerThanTheBudgetIsAnOverrun) {
  ScriptedWaiter waiter(1 * kMs);
  DataTriggeredLoop loop(200 * kMs, 20 * kMs);
  StopFlag stop;
  loop.run(
      waiter,
      [&](const DataCycleInfo& c) {
        if (c.cycle == 2) {
          const timespec ts = to_timespec(40 * kMs);
          nanosleep(&ts, nullptr);
        }
        return c.cycle < 5;
      },
      [](const DataCycleInfo&) {}, stop);
  EXPECT_EQ(loop.counters().overruns, 1u);
  EXPECT_EQ(loop.counters().deadline_misses, 0u);
}

}  // namespace
}  // namespace focrt::rt
