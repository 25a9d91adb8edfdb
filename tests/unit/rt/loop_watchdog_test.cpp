// LoopWatchdog: a loop that keeps beating is never judged stuck; one that stops is, no sooner than the
// stuck time and within one check period after it; and the real action (not the test hook) ends the process
// with kExitLoopStuck and a message naming the process, even while another thread spins.
#include "focrt/rt/loop_watchdog.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "focrt/rt/clock.hpp"

namespace focrt::rt {
namespace {

using namespace std::chrono_literals;

TEST(LoopWatchdog, ABeatingLoopIsNeverStuck) {
  std::atomic<int> fired{0};
  LoopWatchdogOptions o;
  o.process = "test";
  o.stuck_after_ns = 200'000'000;
  o.check_period_ns = 5'000'000;
  o.on_stuck = [&](std::int64_t) { ++fired; };
  auto w = LoopWatchdog::start(o);
  ASSERT_TRUE(w.ok()) << w.error();
  const std::int64_t end = now_ns() + 600'000'000;  // three stuck times
  while (now_ns() < end) {
    (*w)->beat();
    std::this_thread::sleep_for(1ms);
  }
  (*w)->stop();
  EXPECT_EQ(fired.load(), 0);
}

TEST(LoopWatchdog, ASilentLoopIsStuckAfterTheStuckTimeAndNotBefore) {
  std::atomic<std::int64_t> fired_at{0}, stuck_for{0};
  LoopWatchdogOptions o;
  o.process = "test";
  o.stuck_after_ns = 100'000'000;
  o.check_period_ns = 5'000'000;
  o.on_stuck = [&](std::int64_t ns) {
    stuck_for = ns;
    fired_at = now_ns();
  };
  auto w = LoopWatchdog::start(o);
  ASSERT_TRUE(w.ok());
  (*w)->beat();
  const std::int64_t last_beat = now_ns();
  const std::int64_t end = last_beat + 2'000'000'000;
  while (fired_at.load() == 0 && now_ns() < end) std::this_thread::sleep_for(1ms);
  ASSERT_NE(fired_at.load(), 0) << "never judged stuck";
  EXPECT_GE(stuck_for.load(), o.stuck_after_ns);
  EXPECT_GE(fired_at.load() - last_beat, o.stuck_after_ns);
  // One check period late at most, plus scheduling slack of a loaded test machine.
  EXPECT_LT(fired_at.load() - last_beat, o.stuck_after_ns + o.check_period_ns + 50'000'000);
}

TEST(LoopWatchdog, RejectsACheckPeriodLongerThanTheStuckTime) {
  LoopWatchdogOptions o;
  o.stuck_after_ns = 1'000'000;
  o.check_period_ns = 2'000'000;
  EXPECT_FALSE(LoopWatchdog::start(o).ok());
}

TEST(LoopWatchdogDeathTest, AStuckLoopEndsTheProcessWithItsExitCodeAndAMessage) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        LoopWatchdogOptions o;
        o.process = "focrt-spinner";
        o.stuck_after_ns = 50'000'000;
        o.check_period_ns = 5'000'000;
        auto w = LoopWatchdog::start(o);
        if (!w.ok()) std::_Exit(1);
        (*w)->beat();
        volatile std::uint64_t spin = 0;
        const std::int64_t end = now_ns() + 5'000'000'000;
        while (now_ns() < end) spin = spin + 1;  // the stuck loop: alive, spinning, never beating
        std::_Exit(2);
      },
      testing::ExitedWithCode(kExitLoopStuck), "focrt-spinner: RT loop stuck");
}

}  // namespace
}  // namespace focrt::rt
