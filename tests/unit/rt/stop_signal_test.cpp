#include "focrt/rt/stop_signal.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <csignal>
#include <string>
#include <thread>

#include "focrt/rt/clock.hpp"
#include "focrt/rt/periodic_loop.hpp"

namespace focrt::rt {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// SIGTERM (systemd, focrt launch) and SIGINT (Ctrl-C) both stop a process.
class StopSignalEach : public ::testing::TestWithParam<int> {};

TEST_P(StopSignalEach, SetsTheProcessStopFlag) {
  const int sig = GetParam();
  ASSERT_TRUE(install_stop_signal_handlers().ok());
  process_stop_flag().reset();
  ASSERT_EQ(raise(sig), 0);
  EXPECT_TRUE(process_stop_flag().requested());
  EXPECT_EQ(last_stop_signal(), sig);
  process_stop_flag().reset();
}

INSTANTIATE_TEST_SUITE_P(StopSignal, StopSignalEach, ::testing::Values(SIGTERM, SIGINT),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(i.param == SIGTERM ? "Sigterm" : "Sigint");
                         });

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
