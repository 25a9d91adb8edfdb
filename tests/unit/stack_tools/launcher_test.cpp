// Process supervision: the stack a deployment needs, ordered start, death reports, reverse-order stop
// with SIGKILL for a child that ignores SIGTERM, CPU accounting.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "focrt/config/deployment.hpp"
#include "focrt/stack_tools/launcher.hpp"

namespace fr = focrt::stack_tools;

namespace {

focrt::config::Deployment load(const std::string& name) {
  auto d = focrt::config::load_deployment(std::string(FOCRT_CONFIG_DIR) + "/" + name);
  EXPECT_TRUE(d.ok()) << d.error();
  return d.ok() ? *d : focrt::config::Deployment{};
}

}  // namespace

TEST(Launcher, SimulatedLegNeedsMotorSimAndTelemetryInStartOrder) {
  const auto d = load("sim_leg.yaml");
  const auto names = fr::stack_process_names(d);
  const std::vector<std::string> expected{"focrt-motor-sim", "focrt-can-transport", "focrt-supervisor",
                                          "focrt-impedance", "focrt-telemetry"};
  EXPECT_EQ(names, expected);
}

TEST(Launcher, MissingExecutablesAreNamed) {
  const auto d = load("sim_single_motor.yaml");
  fr::StackPlanOptions o;
  o.search_dirs = {"/nonexistent"};
  const auto saved = std::string(std::getenv("PATH") ? std::getenv("PATH") : "");
  setenv("PATH", "/nonexistent", 1);
  auto plan = fr::plan_stack(d, o);
  setenv("PATH", saved.c_str(), 1);
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().find("focrt-supervisor"), std::string::npos);
}

TEST(Launcher, ReportsAChildThatExits) {
  fr::ProcessGroup g;
  ASSERT_TRUE(g.start(fr::ChildSpec{"false", "/bin/false", {}, "", {}}).ok());
  std::vector<fr::ProcessGroup::Exit> exits;
  for (int i = 0; i < 200 && exits.empty(); ++i) {
    exits = g.reap();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_TRUE(WIFEXITED(exits[0].wait_status));
  EXPECT_EQ(WEXITSTATUS(exits[0].wait_status), 1);
  EXPECT_NE(exits[0].describe().find("exited with status 1"), std::string::npos);
}

TEST(Launcher, StopsInReverseOrderAndKillsAChildThatIgnoresSigterm) {
  fr::ProcessGroup g;
  const std::string log = "/tmp/focrt-launcher-test-" + std::to_string(::getpid()) + ".log";
  ASSERT_TRUE(g.start(fr::ChildSpec{"first",
                                    "/bin/sh",
                                    {"-c", "trap 'echo first >> " + log +
                                               "; exit 0' TERM; while :; do sleep 0.01; done"},
                                    "",
                                    {}})
                  .ok());
  ASSERT_TRUE(g.start(fr::ChildSpec{
                          "stubborn",
                          "/bin/sh",
                          {"-c", "trap '' TERM; echo stubborn >> " + log + "; while :; do sleep 0.01; done"},
                          "",
                          {}})
                  .ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto exits = g.stop_all(std::chrono::milliseconds(300));
  ASSERT_EQ(exits.size(), 2u);
  EXPECT_EQ(exits[0].name, "stubborn");
  EXPECT_TRUE(WIFSIGNALED(exits[0].wait_status));
  EXPECT_EQ(WTERMSIG(exits[0].wait_status), SIGKILL);
  EXPECT_EQ(exits[1].name, "first");
  EXPECT_TRUE(WIFEXITED(exits[1].wait_status));
  EXPECT_FALSE(g.any_running());
  for (const auto& e : exits) EXPECT_NE(::kill(e.pid, 0), 0);  // really gone
  std::ifstream f(log);
  std::string a, b;
  f >> a >> b;
  EXPECT_EQ(a, "stubborn");  // started (wrote on start)
  EXPECT_EQ(b, "first");     // then first got SIGTERM after stubborn was killed
  std::remove(log.c_str());
}

TEST(Launcher, ChildLogGetsItsOutput) {
  fr::ProcessGroup g;
  const std::string log = "/tmp/focrt-launcher-log-" + std::to_string(::getpid()) + ".log";
  ASSERT_TRUE(g.start(fr::ChildSpec{"echo", "/bin/sh", {"-c", "echo hello; echo err >&2"}, log, {}}).ok());
  for (int i = 0; i < 200 && g.any_running(); ++i) {
    g.reap();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::ifstream f(log);
  std::string a, b;
  f >> a >> b;
  EXPECT_EQ(a, "hello");
  EXPECT_EQ(b, "err");
  std::remove(log.c_str());
}

TEST(Launcher, CpuTimeOfABusyChildGrows) {
  fr::ProcessGroup g;
  ASSERT_TRUE(g.start(fr::ChildSpec{"busy", "/bin/sh", {"-c", "while :; do :; done"}, "", {}}).ok());
  const pid_t pid = g.pid_of("busy");
  const double a = fr::process_cpu_seconds(pid);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double b = fr::process_cpu_seconds(pid);
  g.stop_all(std::chrono::milliseconds(500));
  EXPECT_GE(a, 0.0);
  EXPECT_GT(b, a);
}

TEST(Launcher, ReadinessIsTheChildsOwnReadyOnItsNotifySocketNotAnInheritedOne) {
  setenv("NOTIFY_SOCKET", "@focrt-launcher-test-bogus", 1);  // as if the launcher ran under systemd
  const std::string journal = "/tmp/focrt-launcher-ready-" + std::to_string(::getpid());
  fr::ProcessGroup g;
  ASSERT_TRUE(
      g.start(fr::ChildSpec{"slow", FAKE_CHILD, {"slow", journal, "--ready-after", "200"}, "", {}, true})
          .ok());
  ASSERT_TRUE(g.start(fr::ChildSpec{"plain", "/bin/sh", {"-c", "sleep 0.5"}, "", {}}).ok());
  unsetenv("NOTIFY_SOCKET");
  EXPECT_TRUE(g.poll_ready().empty());  // not yet
  std::vector<std::string> ready;
  const auto t0 = std::chrono::steady_clock::now();
  while (ready.empty() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
    ready = g.poll_ready();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(150));
  EXPECT_EQ(ready, std::vector<std::string>{"slow"});
  EXPECT_TRUE(g.poll_ready().empty());  // reported once
  EXPECT_FALSE(g.children()[1].ready);  // without notify_ready a child never is
  g.stop_all(std::chrono::milliseconds(1000));
  std::remove(journal.c_str());
}
