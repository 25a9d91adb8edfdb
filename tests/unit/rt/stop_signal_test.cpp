#include "focrt/rt/stop_signal.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <csignal>
#include <thread>

#include "focrt/rt/clock.hpp"
#include "focrt/rt/periodic_loop.hpp"

namespace focrt::rt {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(StopSignal, SigtermSetsTheProcessStopFlag) {
  ASSERT_TRUE(install_stop_signal_handlers().ok());
  process_stop_flag().reset();
  ASSERT_EQ(raise(SIGTERM), 0);
  EXPECT_TRUE(process_stop_flag().requested());
  EXPECT_EQ(last_stop_signal(), SIGTERM);
  process_stop_flag().reset();
}

TEST(StopSignal, SigintSetsTheProcessStopFlag) {
  ASSERT_TRUE(install_stop_signal_handlers().ok());
  process_stop_flag().reset();
  ASSERT_EQ(raise(SIGINT), 0);
  EXPECT_TRUE(process_stop_flag().requested());
  EXPECT_EQ(last_stop_signal(), SIGINT);
  process_stop_flag().reset();
}

TEST(StopSignal, SigtermInterruptsALoopSleepingOnALongPeriod) {
  ASSERT_TRUE(install_stop_signal_handlers().ok());
  process_stop_flag().reset();
  PeriodicLoop loop(2'000 * kMs);  // a 2 s period: only the signal can end the sleep early
  const pthread_t loop_thread = pthread_self();
  std::thread killer([loop_thread] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    pthread_kill(loop_thread, SIGTERM);
  });
  const std::int64_t t0 = now_ns();
  int cycles = 0;
  loop.run([&](const CycleInfo&) { ++cycles; });
  const std::int64_t elapsed = now_ns() - t0;
  killer.join();
  EXPECT_EQ(cycles, 0);
  EXPECT_LT(elapsed, 1'000 * kMs);
  process_stop_flag().reset();
}

}  // namespace
}  // namespace focrt::rt
