// LoopWatchdog: a loop that keeps beating is never judged stuck, nor is one that is silent without
// running (stopped, blocked); one that spins without beating is, once it has burnt the stuck time of CPU;
// and the real action (not the test hook) ends the process with kExitLoopStuck and a message naming it.
#include "focrt/rt/loop_watchdog.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <functional>
#include <thread>

#include "focrt/rt/clock.hpp"

namespace focrt::rt {
namespace {

using namespace std::chrono_literals;

LoopWatchdogOptions options(std::int64_t stuck_after_ns, std::function<void(std::int64_t)> on_stuck) {
  LoopWatchdogOptions o;
  o.process = "test";
  o.stuck_after_ns = stuck_after_ns;
  o.check_period_ns = 5'000'000;
  o.on_stuck = std::move(on_stuck);
  return o;
}

TEST(LoopWatchdog, ABeatingLoopIsNeverStuck) {
  std::atomic<int> fired{0};
  const LoopWatchdogOptions o = options(200'000'000, [&](std::int64_t) { ++fired; });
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

TEST(LoopWatchdog, ASilentLoopThatDoesNotRunIsNotStuck) {
  std::atomic<int> fired{0};
  const LoopWatchdogOptions o = options(50'000'000, [&](std::int64_t) { ++fired; });
  auto w = LoopWatchdog::start(o);
  ASSERT_TRUE(w.ok());
  (*w)->beat();
  std::this_thread::sleep_for(400ms);  // eight stuck times of wall time, almost no CPU time
  (*w)->stop();
  EXPECT_EQ(fired.load(), 0);
}

TEST(LoopWatchdog, ASpinningLoopIsStuckOnceItHasBurntTheStuckTimeAndNotBefore) {
  std::atomic<std::int64_t> spun{0};
  std::atomic<bool> fired{false};
  const LoopWatchdogOptions o = options(100'000'000, [&](std::int64_t ns) {
    spun = ns;
    fired = true;
  });
  auto w = LoopWatchdog::start(o);
  ASSERT_TRUE(w.ok());
  (*w)->beat();
  timespec t0{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
  const std::int64_t end = now_ns() + 5'000'000'000;
  while (!fired.load() && now_ns() < end) {
  }  // the stuck loop: spinning, never beating
  timespec t1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  const std::int64_t burnt = (t1.tv_sec - t0.tv_sec) * 1'000'000'000LL + (t1.tv_nsec - t0.tv_nsec);
  ASSERT_TRUE(fired.load()) << "never judged stuck";
  EXPECT_GE(spun.load(), o.stuck_after_ns);
  EXPECT_GE(burnt, o.stuck_after_ns - o.check_period_ns);
  // Noticed soon after the threshold: a check period, plus what the scheduler makes the (SCHED_OTHER, in
  // this test) watchdog thread wait on a loaded machine while the spinner keeps its CPU.
  EXPECT_LT(burnt, o.stuck_after_ns + 100'000'000);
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
