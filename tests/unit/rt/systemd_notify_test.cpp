#include "focrt/rt/systemd_notify.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "focrt/rt/alloc_guard.hpp"
#include "focrt/rt/clock.hpp"

namespace focrt::rt {
namespace {

// A stand-in for systemd's notification socket.
class NotifySocket {
 public:
  NotifySocket() {
    path_ = "/tmp/focrt-notify-test-" + std::to_string(getpid());
    unlink(path_.c_str());
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path_.c_str());
    bound_ = bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    timeval tv{1, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  ~NotifySocket() {
    close(fd_);
    unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  const std::string& path() const { return path_; }
  std::string receive() {
    char buf[256] = {};
    const ssize_t n = recv(fd_, buf, sizeof(buf) - 1, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

class SystemdNotifierTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(socket_.bound());
    setenv("NOTIFY_SOCKET", socket_.path().c_str(), 1);
    setenv("WATCHDOG_USEC", "200000", 1);  // WatchdogSec=0.2
    setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  }
  void TearDown() override {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
  }
  NotifySocket socket_;
};

TEST_F(SystemdNotifierTest, ReadyAndStoppingReachTheNotifySocket) {
  SystemdNotifier n;
  ASSERT_TRUE(n.enabled());
  n.ready();
  EXPECT_EQ(socket_.receive(), "READY=1");
  n.stopping();
  EXPECT_EQ(socket_.receive(), "STOPPING=1");
}

TEST_F(SystemdNotifierTest, WatchdogIsKickedAtHalfTheInterval) {
  SystemdNotifier n;
  ASSERT_EQ(n.watchdog_interval_ns(), 200'000'000);
  const std::int64_t t0 = now_ns();
  EXPECT_FALSE(n.kick_if_due(t0 + 50'000'000));  // a quarter of the interval: too early
  EXPECT_TRUE(n.kick_if_due(t0 + 100'000'000));  // half: kick
  EXPECT_EQ(socket_.receive(), "WATCHDOG=1");
  EXPECT_FALSE(n.kick_if_due(t0 + 150'000'000));  // only 50 ms since the last kick
  EXPECT_TRUE(n.kick_if_due(t0 + 200'000'000));
  EXPECT_EQ(socket_.receive(), "WATCHDOG=1");
}

TEST_F(SystemdNotifierTest, WatchdogKicksAllocateNothingAndNeverBlockOnAFullQueue) {
  SystemdNotifier n;
  const std::int64_t t0 = now_ns();
  AllocationGuard guard;
  int sent = 0;
  // Nobody reads the socket: its datagram queue fills (net.unix.max_dgram_qlen, 10 by default); the kicks
  // beyond that must fail at once, counted, instead of blocking the loop.
  for (int i = 1; i <= 200; ++i) sent += n.kick_if_due(t0 + i * 100'000'000LL);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(sent, 0);
  EXPECT_EQ(static_cast<std::uint64_t>(sent) + n.kick_failures(), 200u);
  EXPECT_GT(n.kick_failures(), 0u);
  EXPECT_LT(now_ns() - t0, 1'000'000'000);
}

TEST(SystemdNotifier, WithoutSystemdEveryCallIsANoOp) {
  unsetenv("NOTIFY_SOCKET");
  SystemdNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_EQ(n.watchdog_interval_ns(), 0);
  n.ready();
  EXPECT_FALSE(n.kick_if_due(now_ns() + 10'000'000'000));
}

}  // namespace
}  // namespace focrt::rt
