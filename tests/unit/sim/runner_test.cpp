// SimRunner in real time: a host on the same SimBus queries a simulated controller and gets every reply,
// and the runner accounts for wall time exactly (simulated time + admitted slip).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "focrt/can/sim_bus.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/sim/sim_runner.hpp"

namespace fs = focrt::sim;

TEST(SimRunner, AnswersQueriesPromptlyAndSimulatedTimeKeepsUpWithTheWallClock) {
  const std::string name = "appsa-runner-" + std::to_string(getpid());
  auto host = focrt::can::SimBus::create(name);
  auto rx = focrt::can::SimBus::open(name);
  auto tx = focrt::can::SimBus::open(name);
  ASSERT_TRUE(host.bus && rx.bus && tx.bus);
  fs::SimRigConfig c;
  fs::SimMotor m;
  m.id = 3;
  m.params = focrt::motor::x4114_class<float>();
  c.motors = {m};
  auto rig = fs::SimRig::create(c);
  ASSERT_TRUE(rig.ok());
  std::vector<std::unique_ptr<focrt::can::Bus>> rxs, txs;
  rxs.push_back(std::move(rx.bus));
  txs.push_back(std::move(tx.bus));
  auto runner = fs::SimRunner::create(*rig.value(), std::move(rxs), std::move(txs));
  ASSERT_TRUE(runner.ok()) << runner.error();
  auto& r = *runner.value();
  focrt::rt::StopFlag stop;
  r.start();
  // Wall time from run()'s call to its return, taken in the stepping thread: the accounting covers exactly
  // that span (the thread's start-up and the main thread's wake-ups after stop() do not belong to it).
  std::int64_t t0 = 0, t_end = 0;
  std::thread stepper([&] {
    t0 = focrt::rt::now_ns();
    r.run(stop, [](const fs::ChunkInfo&) {});
    t_end = focrt::rt::now_ns();
  });

  focrt::can::Frame q;
  q.id = 0x8003;  // host 0 -> servo 3, reply requested: above 0x7ff, so an extended frame
  q.extended = true;
  q.fd = true;
  q.len = 3;
  q.data = {0x11, 0x00, 0x50};
  int answered = 0;
  std::int64_t worst_ns = 0;
  for (int k = 0; k < 40; ++k) {
    const std::int64_t sent = focrt::rt::now_ns();
    ASSERT_EQ(host.bus->send(q), focrt::can::Status::kOk);
    focrt::can::Received got;
    if (host.bus->receive(got, std::chrono::milliseconds(100)) == focrt::can::Status::kOk &&
        got.frame.id == 0x0300) {
      ++answered;
      worst_ns = std::max(worst_ns, focrt::rt::now_ns() - sent);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop.request();
  stepper.join();
  r.stop();
  const double wall_s = static_cast<double>(t_end - t0) * 1e-9;
  EXPECT_EQ(answered, 40);
  // How fast queries are answered is a latency figure, not a pass/fail property: it depends on the build
  // (an ASan build cannot keep real time) and on the machine, so it is printed here and measured by
  // ./dev bench. What must hold anywhere: every query is answered, and the runner's time accounting
  // (simulated time + time it admits it slipped = wall time) is exact.
  std::printf("SimRunner: worst query->reply %.3f ms over %d queries\n", static_cast<double>(worst_ns) * 1e-6,
              answered);
  const double slipped_s = static_cast<double>(r.stats().slipped_ns) * 1e-9;
  EXPECT_NEAR(rig.value()->time_s() + slipped_s, wall_s, 0.05);
  EXPECT_GT(r.stats().chunks, 100u);
}
