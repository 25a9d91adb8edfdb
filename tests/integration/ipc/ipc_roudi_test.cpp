// iceoryx channels against a private RouDi started for this test process (one RouDi per host: these tests
// are RUN_SERIAL and stop RouDi and remove its files when done).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/alloc_guard.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/data_loop.hpp"
#include "ipc_support.hpp"

namespace focrt::ipc {
namespace {

using interfaces::MotorStates;
constexpr std::int64_t kMs = 1'000'000;

std::string g_skip_reason;

// RouDi's lifetime is tied to this test process through a small reaper child: RouDi, when told to stop,
// sends SIGTERM to every process still registered with it, so it must be stopped only after this process
// (and its iceoryx runtime) is gone. The reaper starts RouDi, reports back, waits for the end of the pipe
// that this process holds open until it exits, then stops RouDi and removes its files.
class RoudiEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    // Another RouDi (someone else's test run) owns the host: wait a while for it to go away.
    for (int i = 0; i < 300 && roudi_running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    int ready[2];
    int life[2];
    if (pipe2(ready, O_CLOEXEC) != 0 || pipe2(life, O_CLOEXEC) != 0) {
      g_skip_reason = "pipe2 failed";
      return;
    }
    const pid_t reaper = fork();
    if (reaper == 0) {
      close(ready[0]);
      close(life[1]);
      RoudiProcess::Options o;
      o.config_file = FOCRT_ROUDI_CONFIG;
      o.log_file = "/tmp/focrt-test-roudi-" + std::to_string(getppid()) + ".log";
      auto r = RoudiProcess::start(o);
      const std::string msg = r.ok() ? std::string() : r.error();
      if (!msg.empty()) (void)!write(ready[1], msg.data(), msg.size());
      close(ready[1]);
      if (!r.ok()) _exit(1);
      char c;
      while (read(life[0], &c, 1) > 0) {
      }
      const bool stopped = r->stop(std::chrono::milliseconds(10'000)).ok();
      std::filesystem::remove(o.log_file);
      _exit(stopped ? 0 : 1);
    }
    close(ready[1]);
    close(life[0]);  // life[1] stays open (close-on-exec) until this process exits
    std::string msg;
    char buf[256];
    ssize_t n = 0;
    while ((n = read(ready[0], buf, sizeof(buf))) > 0) msg.append(buf, static_cast<std::size_t>(n));
    close(ready[0]);
    if (reaper < 0) msg = "fork failed";
    if (!msg.empty()) {
      g_skip_reason = msg;
      return;
    }
    const auto s = init_runtime("focrt-ipc-test-" + std::to_string(getpid()));
    if (!s.ok()) g_skip_reason = s.message();
  }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new RoudiEnvironment);

#define REQUIRE_ROUDI() \
  if (!g_skip_reason.empty()) GTEST_SKIP() << g_skip_reason

std::string log_path(const char* what) {
  return "/tmp/focrt-ipc-" + std::string(what) + "-" + std::to_string(getpid()) + ".log";
}

// Removes this test's peer logs when the test passed (kept for diagnosis otherwise).
class IpcRoudi : public ::testing::Test {
 protected:
  void TearDown() override {
    focrt::ipc::remove_stale_observer_rings();  // rings of the peers this test killed
    if (HasFailure()) return;
    for (const char* w : {"xproc", "wake", "drops", "drops2", "loop", "victim", "next"})
      std::filesystem::remove(log_path(w));
  }
};

TEST_F(IpcRoudi, MotorStatesCrossProcessesInOrderWithTheirContent) {
  REQUIRE_ROUDI();
  auto sub = Subscriber<MotorStates>::create("xproc", SubscriberOptions{.queue_capacity = 256});
  auto waiter = Waiter::create();
  ASSERT_TRUE(sub.ok() && waiter.ok());
  ASSERT_TRUE(waiter->attach(*sub).ok());
  const pid_t peer =
      test::spawn(FOCRT_IPC_PEER, {"publish", "xproc", "200", "500", "1000"}, log_path("xproc"));
  ASSERT_GT(peer, 0);
  std::uint64_t expected = 1;
  int received = 0;
  const std::int64_t deadline = rt::now_ns() + 10'000 * kMs;
  while (received < 200 && rt::now_ns() < deadline) {
    if (!waiter->wait_for_ns(100 * kMs)) continue;
    MotorStates m;
    while (sub->take(m)) {
      EXPECT_EQ(m.seq, expected);
      EXPECT_EQ(m.motor_count, 1u);
      EXPECT_DOUBLE_EQ(m.motors[0].position_rad, 1000.0 + static_cast<double>(m.seq));
      expected = m.seq + 1;
      ++received;
    }
  }
  EXPECT_EQ(received, 200);
  EXPECT_EQ(sub->sequence_gaps(), 0u);
  EXPECT_EQ(test::wait_exit(peer, std::chrono::seconds(5)), std::optional<int>(0))
      << test::read_file(log_path("xproc"));
}

TEST_F(IpcRoudi, WaitSetWakesOnDataAndTimesOutWithout) {
  REQUIRE_ROUDI();
  auto sub = Subscriber<MotorStates>::create("wake", SubscriberOptions{.queue_capacity = 16});
  auto waiter = Waiter::create();
  ASSERT_TRUE(sub.ok() && waiter.ok());
  ASSERT_TRUE(waiter->attach(*sub).ok());

  const std::int64_t t0 = rt::now_ns();
  EXPECT_FALSE(waiter->wait_for_ns(50 * kMs));
  EXPECT_GE(rt::now_ns() - t0, 50 * kMs);

  const pid_t peer = test::spawn(FOCRT_IPC_PEER, {"publish", "wake", "20", "20000", "0"}, log_path("wake"));
  ASSERT_GT(peer, 0);
  int woke = 0;
  rt::LatencyHistogram latency;
  const std::int64_t deadline = rt::now_ns() + 10'000 * kMs;
  while (woke < 20 && rt::now_ns() < deadline) {
    if (!waiter->wait_for_ns(200 * kMs)) continue;
    const std::int64_t wake = rt::now_ns();
    MotorStates m;
    while (sub->take(m)) {
      latency.record(wake - m.publish_time_ns);
      ++woke;
    }
  }
  EXPECT_EQ(woke, 20);
  // Publish -> wake-up across processes; generous for a shared 2-core VM.
  EXPECT_LT(latency.percentile_ns(0.5), 5 * kMs);
  std::printf("WaitSet wake latency across processes: p50 %lld us, max %lld us (n=%llu)\n",
              static_cast<long long>(latency.percentile_ns(0.5) / 1000),
              static_cast<long long>(latency.max_ns() / 1000),
              static_cast<unsigned long long>(latency.count()));
  EXPECT_EQ(test::wait_exit(peer, std::chrono::seconds(5)), std::optional<int>(0));
}

TEST_F(IpcRoudi, DiscardOldestKeepsTheNewestAndCountsTheDrops) {
  REQUIRE_ROUDI();
  auto sub = Subscriber<MotorStates>::create("drops", SubscriberOptions{.queue_capacity = 4});
  ASSERT_TRUE(sub.ok());
  // 100 samples as fast as possible into a 4-deep queue nobody reads: the publisher must not block.
  const std::int64_t t0 = rt::now_ns();
  const pid_t peer = test::spawn(FOCRT_IPC_PEER, {"publish", "drops", "100", "0", "0"}, log_path("drops"));
  ASSERT_GT(peer, 0);
  ASSERT_EQ(test::wait_exit(peer, std::chrono::seconds(10)), std::optional<int>(0))
      << test::read_file(log_path("drops"));
  EXPECT_LT(rt::now_ns() - t0, 8'000 * kMs);
  MotorStates m;
  std::vector<std::uint64_t> seqs;
  while (sub->take(m)) seqs.push_back(m.seq);
  ASSERT_EQ(seqs, (std::vector<std::uint64_t>{97, 98, 99, 100}));
  EXPECT_GE(sub->missed_data_events(), 1u);
  // Seen seq 97 first: the 96 before it are unaccounted; gaps count from the first sample received, so
  // a second burst shows the exact count.
  EXPECT_EQ(sub->sequence_gaps(), 0u);
  const pid_t again = test::spawn(FOCRT_IPC_PEER, {"publish", "drops", "300", "0", "0"}, log_path("drops2"));
  ASSERT_EQ(test::wait_exit(again, std::chrono::seconds(10)), std::optional<int>(0));
  std::uint64_t taken = 0;
  while (sub->take(m)) ++taken;
  EXPECT_EQ(taken, 4u);
  EXPECT_EQ(m.seq, 300u);
}

TEST_F(IpcRoudi, SequenceGapsCountExactlyTheSamplesLost) {
  REQUIRE_ROUDI();
  auto pub = Publisher<MotorStates>::create("gaps");
  auto sub = Subscriber<MotorStates>::create("gaps", SubscriberOptions{.queue_capacity = 4});
  ASSERT_TRUE(pub.ok() && sub.ok());
  for (int i = 0; i < 200 && !pub->has_subscribers(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(pub->has_subscribers());
  MotorStates m;
  pub->publish_with([](MotorStates& x) { x.seq = 1; });
  ASSERT_TRUE(sub->take(m));
  for (std::uint64_t s = 2; s <= 50; ++s)
    pub->publish_with([s](MotorStates& x) { x.seq = s; });  // 49 into 4 slots
  std::uint64_t taken = 0;
  while (sub->take(m)) ++taken;
  EXPECT_EQ(taken, 4u);
  EXPECT_EQ(sub->sequence_gaps(), 49u - 4u);
  EXPECT_EQ(sub->missed_data_events(), 1u);
}

TEST_F(IpcRoudi, TopicsOfAnotherRobotAreNotReceived) {
  REQUIRE_ROUDI();
  auto pub = Publisher<MotorStates>::create("robot-a");
  auto sub = Subscriber<MotorStates>::create("robot-b", SubscriberOptions{.queue_capacity = 4});
  ASSERT_TRUE(pub.ok() && sub.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_FALSE(pub->has_subscribers());
  pub->publish(MotorStates{});
  MotorStates m;
  EXPECT_FALSE(sub->take(m));
}

TEST_F(IpcRoudi, PublishWaitTakeLoopAllocatesNothingAfterActivation) {
  REQUIRE_ROUDI();
  auto pub = Publisher<MotorStates>::create("alloc");
  auto sub = Subscriber<MotorStates>::create("alloc", SubscriberOptions{.queue_capacity = 1});
  auto waiter = Waiter::create();
  ASSERT_TRUE(pub.ok() && sub.ok() && waiter.ok());
  ASSERT_TRUE(waiter->attach(*sub).ok());
  for (int i = 0; i < 200 && !pub->has_subscribers(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(pub->has_subscribers());
  MotorStates m;
  auto cycle = [&](std::uint64_t seq) {
    pub->publish_with([seq](MotorStates& x) {
      x.seq = seq;
      x.publish_time_ns = rt::now_ns();
    });
    const bool woke = waiter->wait_for_ns(100 * kMs);
    const bool took = sub->take(m);
    return woke && took;
  };
  for (std::uint64_t s = 1; s <= 10; ++s) ASSERT_TRUE(cycle(s));  // warm-up (first use of each path)
  rt::AllocationGuard guard;
  int ok = 0;
  for (std::uint64_t s = 11; s <= 2010; ++s) ok += cycle(s);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(ok, 2000);
  EXPECT_EQ(m.seq, 2010u);
}

TEST_F(IpcRoudi, DataTriggeredLoopRunsOnTheWaiter) {
  REQUIRE_ROUDI();
  auto sub = Subscriber<MotorStates>::create("loop", SubscriberOptions{.queue_capacity = 1});
  auto waiter = Waiter::create();
  ASSERT_TRUE(sub.ok() && waiter.ok());
  ASSERT_TRUE(waiter->attach(*sub).ok());
  const pid_t peer = test::spawn(FOCRT_IPC_PEER, {"publish", "loop", "50", "2000", "0"}, log_path("loop"));
  ASSERT_GT(peer, 0);
  rt::DataTriggeredLoop loop(/*deadline_ns=*/3'000 * kMs, /*budget_ns=*/50 * kMs);
  rt::StopFlag stop;
  MotorStates m;
  loop.run(
      *waiter,
      [&](const rt::DataCycleInfo&) {
        while (sub->take(m)) {
        }
        return m.seq < 50;
      },
      [&](const rt::DataCycleInfo&) { return false; }, stop);
  EXPECT_EQ(m.seq, 50u);
  EXPECT_EQ(loop.counters().deadline_misses, 0u);
  EXPECT_EQ(test::wait_exit(peer, std::chrono::seconds(5)), std::optional<int>(0));
}

TEST_F(IpcRoudi, PublisherKilledWithSigkillDoesNotWedgeTheOthers) {
  REQUIRE_ROUDI();
  auto sub = Subscriber<MotorStates>::create("sigkill", SubscriberOptions{.queue_capacity = 64});
  ASSERT_TRUE(sub.ok());
  const pid_t victim = test::spawn(FOCRT_IPC_PEER, {"hold", "sigkill", "5000"}, log_path("victim"));
  ASSERT_GT(victim, 0);
  MotorStates m;
  bool got = false;
  for (int i = 0; i < 500 && !got; ++i) {
    got = sub->take(m);
    if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(got) << test::read_file(log_path("victim"));
  EXPECT_GT(m.motors[0].position_rad, 5000.0);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  EXPECT_EQ(test::wait_exit(victim, std::chrono::seconds(2)), std::optional<int>(128 + SIGKILL));
  // A SIGKILLed process cannot remove its own runtime socket; nobody else does either.
  const std::string victim_socket = "/tmp/focrt-ipc-peer-" + std::to_string(victim);
  std::filesystem::remove(victim_socket);
  std::filesystem::remove(victim_socket + ".lock");

  // RouDi survives, and a new publisher on the same topic reaches the same subscriber.
  EXPECT_TRUE(roudi_running());
  while (sub->take(m)) {
  }
  const pid_t next =
      test::spawn(FOCRT_IPC_PEER, {"publish", "sigkill", "30", "1000", "1000000"}, log_path("next"));
  ASSERT_GT(next, 0);
  int fresh = 0;
  const std::int64_t deadline = rt::now_ns() + 10'000 * kMs;
  while (fresh < 30 && rt::now_ns() < deadline) {
    if (sub->take(m)) {
      if (m.motors[0].position_rad > 1000000.0) ++fresh;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  EXPECT_EQ(fresh, 30);
  EXPECT_EQ(test::wait_exit(next, std::chrono::seconds(10)), std::optional<int>(0))
      << test::read_file(log_path("next"));
  EXPECT_TRUE(roudi_running());
  // The victim stays registered (focrt's RouDi runs without process monitoring, docs/host-stack.md "Process
  // death"), so RouDi 2.0.3 aborts when the reaper stops it (POSH__ROUDI_PROCESS_SHUTDOWN_FAILED, after
  // SIGTERM to the dead pid fails); RoudiProcess::stop() removes what it leaves.
}

}  // namespace
}  // namespace focrt::ipc
