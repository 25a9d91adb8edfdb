// RouDi after publishers die inside a publish (iceoryx 2.0.3,
// github.com/eclipse-iceoryx/iceoryx/issues/2193). A publish holds the
// publisher port's shared-memory mutex, which is not robust: a SIGKILL there leaves it locked for ever.
// These tests kill publishers that spend most of their time inside a publish, so that at least one of them
// dies holding the lock, and check (1) that RouDi as focrt starts it (process monitoring off) keeps serving
// registrations and connections, (2) that a RouDi with its monitoring on wedges for good when it removes
// such a process, (3) that a new subscriber on such a publisher's topic wedges it even with monitoring off;
// and that ipc::RoudiWatchdog reports each wedge. This process never registers with iceoryx
// itself: each test starts its own RouDi and only peers register.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "focrt/ipc/observer_ring.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "ipc_support.hpp"

namespace focrt::ipc {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr int kVictims = 4;  // killed before checking that RouDi still serves
// Killed one by one until RouDi wedges: a storm publisher dies inside a publish, holding the lock, in
// roughly half the kills or more (fewer on a loaded machine).
constexpr int kMaxVictimsUntilWedge = 12;

std::string log_path(const std::string& what) {
  return "/tmp/focrt-ipc-wedge-" + what + "-" + std::to_string(getpid()) + ".log";
}

std::optional<RoudiProcess> start_roudi(bool monitoring) {
  for (int i = 0; i < 300 && roudi_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  RoudiProcess::Options o;
  o.config_file = FOCRT_ROUDI_CONFIG;
  o.log_file = log_path("roudi");
  o.process_monitoring = monitoring;
  auto r = RoudiProcess::start(o);
  if (!r.ok()) {
    ADD_FAILURE() << r.error();
    return std::nullopt;
  }
  return std::move(*r);
}

// Starts a storm publisher, lets it run `run_ms`, SIGKILLs it and reaps it.
void kill_a_storm_publisher(const std::string& robot, int run_ms) {
  const pid_t victim = test::spawn(FOCRT_IPC_PEER, {"storm", robot, "4"}, log_path("storm"));
  ASSERT_GT(victim, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(run_ms));
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  EXPECT_EQ(test::wait_exit(victim, std::chrono::seconds(2)), std::optional<int>(128 + SIGKILL));
  std::filesystem::remove("/tmp/focrt-ipc-peer-" + std::to_string(victim));
  std::filesystem::remove("/tmp/focrt-ipc-peer-" + std::to_string(victim) + ".lock");
}

// Polls the watchdog for `ms`; its first finding, "" if none.
std::string watch(RoudiWatchdog& w, int ms) {
  const std::int64_t end = rt::now_ns() + ms * kMs;
  while (rt::now_ns() < end) {
    if (std::string f = w.poll(rt::now_ns()); !f.empty()) return f;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {};
}

// A new publisher and a new subscriber, both registering now, must connect: registration and discovery.
bool new_processes_connect(const std::string& robot, std::chrono::seconds timeout = std::chrono::seconds(8)) {
  const pid_t rx = test::spawn(FOCRT_IPC_PEER, {"receive", robot, "20"}, log_path("rx"));
  const pid_t tx = test::spawn(FOCRT_IPC_PEER, {"publish", robot, "200", "1000", "0"}, log_path("tx"));
  const auto rx_exit = test::wait_exit(rx, timeout);
  const auto tx_exit = test::wait_exit(tx, timeout);
  return rx_exit == std::optional<int>(0) && tx_exit == std::optional<int>(0);
}

TEST(IpcRoudiWedge, FocrtsRoudiKeepsServingAfterPublishersDieInsideAPublish) {
  auto roudi = start_roudi(false);
  ASSERT_TRUE(roudi);
  RoudiWatchdog w(roudi->pid(), std::chrono::milliseconds(1000));
  // Each victim on a topic of its own: nothing registers on a dead publisher's topic afterwards.
  for (int i = 0; i < kVictims; ++i) kill_a_storm_publisher("wedge" + std::to_string(i), 300);
  EXPECT_TRUE(new_processes_connect("fresh1")) << test::read_file(log_path("rx"));
  // Past the 1.5 s after which a monitoring RouDi would remove the dead processes.
  EXPECT_EQ(watch(w, 2000), "");
  EXPECT_TRUE(new_processes_connect("fresh2")) << test::read_file(log_path("rx"));
  EXPECT_EQ(watch(w, 200), "");
  (void)roudi->stop();
  focrt::ipc::remove_stale_observer_rings();  // rings of the killed storm publishers
}

TEST(IpcRoudiWedge, MonitoringRoudiWedgesOnRemovingSuchAPublisherAndTheWatchdogSaysSo) {
  auto roudi = start_roudi(true);
  ASSERT_TRUE(roudi);
  RoudiWatchdog w(roudi->pid(), std::chrono::milliseconds(1000));
  std::string finding;
  std::int64_t last_kill = 0;
  for (int i = 0; i < kMaxVictimsUntilWedge && finding.empty(); ++i) {
    kill_a_storm_publisher("wedge", 300);
    last_kill = rt::now_ns();
    // Monitoring removes the dead process after 1.5 s of silence; the watchdog needs 1 s more.
    finding = watch(w, 3500);
  }
  ASSERT_NE(finding, "") << "no victim died holding its port's lock: raise kMaxVictimsUntilWedge";
  EXPECT_NE(finding.find("wedged"), std::string::npos) << finding;
  EXPECT_LT(rt::now_ns() - last_kill, 3500 * kMs);
  // The wedge is real: a process that registers now does not get through.
  EXPECT_FALSE(new_processes_connect("late", std::chrono::seconds(3)));
  (void)roudi->stop(std::chrono::milliseconds(1000));  // SIGTERM does not end a wedged RouDi: SIGKILL
  focrt::ipc::remove_stale_observer_rings();           // rings of the killed storm publishers
  EXPECT_FALSE(roudi_running());
}

// What monitoring off does not avoid: any later port operation on the dead publisher's port, here a new
// subscriber on its topic (RouDi connects it to every publisher of the topic, dead or alive).
TEST(IpcRoudiWedge, NewSubscriberOnADeadPublishersTopicWedgesRoudiAndTheWatchdogSaysSo) {
  auto roudi = start_roudi(false);
  ASSERT_TRUE(roudi);
  RoudiWatchdog w(roudi->pid(), std::chrono::milliseconds(1000));
  std::string finding;
  for (int i = 0; i < kMaxVictimsUntilWedge && finding.empty(); ++i) {
    const std::string topic = "victim" + std::to_string(i);
    kill_a_storm_publisher(topic, 300);
    EXPECT_EQ(watch(w, 300), "");  // the death alone changes nothing
    const pid_t late = test::spawn(FOCRT_IPC_PEER, {"receive", topic, "1"}, log_path("late"));
    finding = watch(w, 1500);
    kill(late, SIGKILL);
    (void)test::wait_exit(late, std::chrono::seconds(2));
  }
  ASSERT_NE(finding, "") << "no victim died holding its port's lock: raise kMaxVictimsUntilWedge";
  EXPECT_NE(finding.find("wedged"), std::string::npos) << finding;
  (void)roudi->stop(std::chrono::milliseconds(1000));
  focrt::ipc::remove_stale_observer_rings();  // rings of the killed storm publishers
  EXPECT_FALSE(roudi_running());
}

}  // namespace
}  // namespace focrt::ipc
