// The register server across two processes: this test is the host; focrt-fw-sim (the real binary) is the
// controller, attached to the same SimBus in lockstep pacing (each received frame advances its simulated
// time by 1 ms), so the assertions hold in simulated time however loaded the machine is.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>

#include "focrt/can/sim_bus.hpp"
#include "focrt/protocol/protocol.hpp"

namespace protocol = focrt::protocol;

namespace {

class TwoProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = "fwcan-2p-" + std::to_string(::getpid());
    auto b = focrt::can::SimBus::create(name_);
    ASSERT_TRUE(b.bus) << b.error;
    bus_ = std::move(b.bus);
    child_ = ::fork();
    ASSERT_GE(child_, 0);
    if (child_ == 0) {
      execl(FOCRT_FW_SIM, FOCRT_FW_SIM, "--bus", name_.c_str(), "--id", "1", "--pace", "lockstep:0.001",
            "--duration", "120", static_cast<char*>(nullptr));
      _exit(127);
    }
    // Wait until the controller answers (each probe also advances its clock by 1 ms: harmless).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      if (query(std::chrono::milliseconds(100))) return;
    }
    FAIL() << "focrt-fw-sim did not answer on the bus";
  }

  void TearDown() override {
    if (child_ > 0) {
      ::kill(child_, SIGTERM);
      int status = 0;
      ::waitpid(child_, &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "focrt-fw-sim exit status " << status;
    }
  }

  std::optional<protocol::ServoState<double>> send(
      protocol::FrameWriter w, bool with_query, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    if (with_query) {
      protocol::QueryFormat q;
      q.q_current = protocol::Resolution::kFloat;
      EXPECT_TRUE(protocol::add_query(w, q));
    }
    const auto bytes = w.finish();
    focrt::can::Frame f;
    f.id = with_query ? 0x8001 : 0x0001;
    f.extended = true;
    f.fd = true;
    f.brs = true;
    f.len = static_cast<std::uint8_t>(bytes.size());
    for (std::size_t i = 0; i < bytes.size(); ++i) f.data[i] = bytes[i];
    EXPECT_EQ(bus_->send(f), focrt::can::Status::kOk);
    if (!with_query) return std::nullopt;
    focrt::can::Received rx;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (bus_->receive(rx, std::chrono::milliseconds(50)) != focrt::can::Status::kOk || rx.is_error)
        continue;
      if (rx.frame.id != 0x100) continue;
      protocol::ServoState<double> s;
      if (protocol::parse_servo_reply(rx.frame.payload(), s).ok()) return s;
    }
    return std::nullopt;
  }
  std::optional<protocol::ServoState<double>> query(
      std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    return send(protocol::FrameWriter{}, true, timeout);
  }

  std::string name_;
  std::unique_ptr<focrt::can::SimBus> bus_;
  pid_t child_ = -1;
};

protocol::FrameWriter position(double rev) {
  protocol::FrameWriter w;
  protocol::PositionCommand<double> c;
  c.position_rev = rev;
  c.velocity_rev_s = 0.0;
  EXPECT_TRUE(protocol::add_position(w, c));
  return w;
}

}  // namespace

TEST_F(TwoProcess, PositionCommandReachesTheTargetInTheOtherProcess) {
  std::optional<protocol::ServoState<double>> s;
  for (int i = 0; i < 600; ++i) {
    s = send(position(0.25), true);
    ASSERT_TRUE(s) << "no reply to frame " << i;
  }
  ASSERT_TRUE(s->mode);
  EXPECT_EQ(*s->mode, 10);
  EXPECT_NEAR(s->position_rev, 0.25, 0.005);
}

TEST_F(TwoProcess, CurrentModeAcrossProcesses) {
  protocol::FrameWriter w;
  ASSERT_TRUE(protocol::add_current(w, protocol::CurrentCommand<double>{1.0, 0.0}));
  std::optional<protocol::ServoState<double>> s;
  for (int i = 0; i < 20; ++i) s = send(w, true);
  ASSERT_TRUE(s && s->mode);
  EXPECT_EQ(*s->mode, 9);
  EXPECT_NEAR(s->q_current_A, 1.0, 0.1);
}

TEST_F(TwoProcess, WatchdogExpiresWhenTheClientStopsCommanding) {
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(send(position(0.0), true));
  // From here only queries: each advances the controller's clock by 1 ms and feeds no watchdog.
  // The reply to query k is built after k ms without a command (the servo's default timeout is 0.1 s).
  std::optional<protocol::ServoState<double>> s;
  for (int k = 1; k <= 90; ++k) s = query();
  ASSERT_TRUE(s && s->mode);
  EXPECT_EQ(*s->mode, 10) << "90 ms after the last command";
  for (int k = 91; k <= 115; ++k) s = query();
  ASSERT_TRUE(s && s->mode);
  EXPECT_EQ(*s->mode, 11) << "115 ms after the last command";
}

// One focrt-fw-sim process serving ids 1, 2 and 3 on one SimBus: each answers from its own id, a
// command to one moves only that one, and nobody answers id 4.
TEST(TwoProcessSeveralIds, EachIdIsItsOwnController) {
  const std::string name = "fwcan-ids-" + std::to_string(::getpid());
  auto b = focrt::can::SimBus::create(name);
  ASSERT_TRUE(b.bus) << b.error;
  auto& bus = *b.bus;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    execl(FOCRT_FW_SIM, FOCRT_FW_SIM, "--bus", name.c_str(), "--id", "1", "--id", "2", "--id", "3", "--pace",
          "lockstep:0.001", "--duration", "120", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Sends `w` (plus a query) to `id` and returns the decoded reply from that id, if any comes.
  auto ask = [&](int id, protocol::FrameWriter w,
                 std::chrono::milliseconds timeout) -> std::optional<protocol::ServoState<double>> {
    EXPECT_TRUE(protocol::add_query(w, protocol::QueryFormat{}));
    const auto bytes = w.finish();
    focrt::can::Frame f;
    f.id = 0x8000u | static_cast<std::uint32_t>(id);
    f.extended = true;
    f.fd = true;
    f.len = static_cast<std::uint8_t>(bytes.size());
    for (std::size_t i = 0; i < bytes.size(); ++i) f.data[i] = bytes[i];
    EXPECT_EQ(bus.send(f), focrt::can::Status::kOk);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    focrt::can::Received rx;
    while (std::chrono::steady_clock::now() < deadline) {
      if (bus.receive(rx, std::chrono::milliseconds(50)) != focrt::can::Status::kOk || rx.is_error) continue;
      if (rx.frame.id != (static_cast<std::uint32_t>(id) << 8)) continue;
      protocol::ServoState<double> s;
      if (protocol::parse_servo_reply(rx.frame.payload(), s).ok()) return s;
    }
    return std::nullopt;
  };
  bool up = false;
  for (int i = 0; i < 40 && !up; ++i) up = ask(1, {}, std::chrono::milliseconds(500)).has_value();
  ASSERT_TRUE(up) << "focrt-fw-sim did not answer on the bus";
  for (int id : {1, 2, 3}) {
    protocol::FrameWriter stop;
    ASSERT_TRUE(protocol::add_stop(stop));
    const auto s = ask(id, stop, std::chrono::seconds(5));
    ASSERT_TRUE(s) << "id " << id;
    EXPECT_NEAR(s->voltage_V, 24.0, 0.5) << "id " << id;
  }
  std::optional<protocol::ServoState<double>> s2;
  for (int i = 0; i < 600; ++i) s2 = ask(2, position(0.2), std::chrono::seconds(5));
  ASSERT_TRUE(s2 && s2->mode);
  EXPECT_EQ(*s2->mode, 10);
  EXPECT_NEAR(s2->position_rev, 0.2, 0.005);
  for (int id : {1, 3}) {
    const auto s = ask(id, {}, std::chrono::seconds(5));
    ASSERT_TRUE(s && s->mode) << "id " << id;
    EXPECT_EQ(*s->mode, 0) << "id " << id;
    EXPECT_NEAR(s->position_rev, 0.0, 0.005) << "id " << id;
  }
  EXPECT_FALSE(ask(4, {}, std::chrono::milliseconds(500)).has_value()) << "id 4 is not served";
  ::kill(child, SIGTERM);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "focrt-fw-sim exit status " << status;
}
