// Without RouDi: a clear error within seconds. And RouDi's own start/stop leaves nothing behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <thread>

#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "ipc_support.hpp"

namespace focrt::ipc {
namespace {

constexpr std::int64_t kMs = 1'000'000;

bool wait_until_no_roudi() {
  for (int i = 0; i < 300 && roudi_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return !roudi_running();
}

TEST(IpcNoRoudi, InitRuntimeFailsWithinTheWaitAndSaysHowToStartRoudi) {
  if (!wait_until_no_roudi()) GTEST_SKIP() << "a RouDi is running on this host";
  const std::int64_t t0 = rt::now_ns();
  const auto s = init_runtime("focrt-no-roudi-test", std::chrono::milliseconds(1000));
  const std::int64_t elapsed = rt::now_ns() - t0;
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("RouDi (iceoryx daemon) is not running"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("iox-roudi -c config/roudi.toml"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("focrt launch"), std::string::npos) << s.message();
  EXPECT_GE(elapsed, 1000 * kMs);
  EXPECT_LT(elapsed, 3000 * kMs);
}

TEST(IpcNoRoudi, AProcessWithoutRoudiExitsWithTheMessageWithinSeconds) {
  if (!wait_until_no_roudi()) GTEST_SKIP() << "a RouDi is running on this host";
  const std::string log = "/tmp/focrt-no-roudi-peer-" + std::to_string(getpid()) + ".log";
  const std::int64_t t0 = rt::now_ns();
  const pid_t peer = test::spawn(FOCRT_IPC_PEER, {"publish", "none", "1", "0", "0"}, log);
  ASSERT_GT(peer, 0);
  EXPECT_EQ(test::wait_exit(peer, std::chrono::seconds(10)), std::optional<int>(3));
  EXPECT_LT(rt::now_ns() - t0, 5000 * kMs);
  EXPECT_NE(test::read_file(log).find("iox-roudi -c config/roudi.toml"), std::string::npos)
      << test::read_file(log);
  std::filesystem::remove(log);
}

TEST(IpcNoRoudi, StaleSocketOfAKilledRoudiIsNotMistakenForARunningOne) {
  if (!wait_until_no_roudi()) GTEST_SKIP() << "a RouDi is running on this host";
  RoudiProcess::Options o;
  o.config_file = FOCRT_ROUDI_CONFIG;
  auto roudi = RoudiProcess::start(o);
  ASSERT_TRUE(roudi.ok()) << roudi.error();
  EXPECT_TRUE(roudi_running());
  ASSERT_EQ(kill(roudi->pid(), SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(std::filesystem::exists(kRoudiSocketPath));  // left behind ...
  EXPECT_FALSE(roudi_running());                           // ... but refuses connections
  (void)roudi->stop();                                     // reaps the child, removes the leftovers
  for (const std::string& f : stale_roudi_file_candidates()) EXPECT_FALSE(std::filesystem::exists(f)) << f;
}

TEST(IpcNoRoudi, StoppedRoudiLeavesNoSharedMemoryOrSocket) {
  if (!wait_until_no_roudi()) GTEST_SKIP() << "a RouDi is running on this host";
  RoudiProcess::Options o;
  o.config_file = FOCRT_ROUDI_CONFIG;
  auto roudi = RoudiProcess::start(o);
  ASSERT_TRUE(roudi.ok()) << roudi.error();
  EXPECT_TRUE(std::filesystem::exists("/dev/shm/iceoryx_mgmt"));
  ASSERT_TRUE(roudi->stop().ok());
  EXPECT_FALSE(roudi_running());
  for (const std::string& f : stale_roudi_file_candidates()) EXPECT_FALSE(std::filesystem::exists(f)) << f;
}

TEST(IpcNoRoudi, SecondRoudiIsRefusedWhileOneRuns) {
  if (!wait_until_no_roudi()) GTEST_SKIP() << "a RouDi is running on this host";
  RoudiProcess::Options o;
  o.config_file = FOCRT_ROUDI_CONFIG;
  auto first = RoudiProcess::start(o);
  ASSERT_TRUE(first.ok()) << first.error();
  auto second = RoudiProcess::start(o);
  EXPECT_FALSE(second.ok());
  EXPECT_NE(second.error().find("already running"), std::string::npos);
  EXPECT_TRUE(first->stop().ok());
}

}  // namespace
}  // namespace focrt::ipc
