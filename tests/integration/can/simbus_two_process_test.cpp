// SimBus across processes: the segment, the lock-free ring and the futex wake-up must work between address
// spaces, and a producer process that dies mid-frame must not wedge the others.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <thread>

#include "focrt/can/sim_bus.hpp"

namespace focrt::can {
namespace {

using namespace std::chrono_literals;

std::string unique_name(const char* tag) {
  return std::string(tag) + "-" + std::to_string(getpid());
}

Frame numbered(std::uint32_t id, std::uint32_t n) {
  Frame f;
  f.id = id;
  f.fd = true;
  f.brs = true;
  f.len = 8;
  for (int i = 0; i < 4; ++i) f.data[i] = static_cast<std::uint8_t>(n >> (8 * i));
  return f;
}

std::uint32_t number_of(const Frame& f) {
  return static_cast<std::uint32_t>(f.data[0]) | (static_cast<std::uint32_t>(f.data[1]) << 8) |
         (static_cast<std::uint32_t>(f.data[2]) << 16) | (static_cast<std::uint32_t>(f.data[3]) << 24);
}

int wait_child(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

constexpr std::uint32_t kReady = 0x700;
constexpr std::uint32_t kData = 0x100;
constexpr std::uint32_t kSummary = 0x701;

// Child: announce itself, receive kFrames numbered frames in order, answer with how many arrived in order.
int echo_child(const std::string& name, std::uint32_t frames) {
  auto bus = SimBus::open(name);
  if (!bus.bus) return 10;
  const Filter f{kData, 0x7ff, false, true};
  if (bus.bus->set_filters({&f, 1}) != Status::kOk) return 11;
  if (bus.bus->send(numbered(kReady, 0)) != Status::kOk) return 12;
  std::uint32_t in_order = 0;
  Received r;
  for (std::uint32_t i = 0; i < frames; ++i) {
    if (bus.bus->receive(r, 5s) != Status::kOk) return 13;
    if (number_of(r.frame) == i) ++in_order;
  }
  if (bus.bus->counters().rx_overflow != 0) return 14;
  return bus.bus->send(numbered(kSummary, in_order)) == Status::kOk ? 0 : 15;
}

TEST(SimBusProcesses, FramesCrossProcessesInOrderAndRepliesComeBack) {
  const std::string name = unique_name("twoproc");
  auto bus = SimBus::create(name);
  ASSERT_NE(bus.bus, nullptr) << bus.error;
  constexpr std::uint32_t kFrames = 20000;  // many laps of the 1024-slot ring, paced by the reader's replies
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(echo_child(name, kFrames));
  Received r;
  ASSERT_EQ(bus.bus->receive(r, 5s), Status::kOk);
  ASSERT_EQ(r.frame.id, kReady);
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    ASSERT_EQ(bus.bus->send(numbered(kData, i)), Status::kOk);
    // Stay within the ring so the test checks delivery, not overflow.
    if (i % 512 == 511) std::this_thread::sleep_for(2ms);
  }
  ASSERT_EQ(bus.bus->receive(r, 10s), Status::kOk);
  EXPECT_EQ(r.frame.id, kSummary);
  EXPECT_EQ(number_of(r.frame), kFrames);
  EXPECT_EQ(wait_child(child), 0);
}

TEST(SimBusProcesses, ProducerKilledBetweenClaimAndCommitDoesNotWedgeReaders) {
  const std::string name = unique_name("killed");
  SimBusConfig config;
  config.stale_commit_ns = 20'000'000;
  auto bus = SimBus::create(name, config);
  ASSERT_NE(bus.bus, nullptr) << bus.error;
  auto reader = SimBus::open(name);
  ASSERT_NE(reader.bus, nullptr);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto b = SimBus::open(name);
    if (!b.bus) _exit(1);
    b.bus->abandon_claim_for_test();
    raise(SIGKILL);
  }
  EXPECT_EQ(wait_child(child), 128 + SIGKILL);
  ASSERT_EQ(bus.bus->send(numbered(kData, 7)), Status::kOk);
  Received r;
  ASSERT_EQ(reader.bus->receive(r, 2s), Status::kOk);
  EXPECT_EQ(number_of(r.frame), 7U);
  EXPECT_EQ(reader.bus->counters().rx_stale_skipped, 1U);
}

TEST(SimBusProcesses, StaleSegmentOfADeadCreatorIsRemoved) {
  const std::string name = unique_name("stale");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto b = SimBus::create(name);
    _exit(b.bus ? 0 : 1);  // _exit: no destructor, the segment stays behind as after a crash
  }
  ASSERT_EQ(wait_child(child), 0);
  ASSERT_NE(SimBus::open(name).bus, nullptr);  // left behind
  EXPECT_GE(SimBus::remove_stale_segments(), 1);
  EXPECT_EQ(SimBus::open(name).bus, nullptr);
}

}  // namespace
}  // namespace focrt::can
