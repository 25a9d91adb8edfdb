// The real focrt-motor-sim and focrt-can-transport binaries on a simulated bus with a private RouDi:
// vetted commands published in shared memory move the simulated motor, the diagnostic proxy reaches the
// firmware console, the firmware watchdog stops the motor once commands cease (the transport only
// queries), the simulator publishes the true joint angle, and SIGTERM ends both processes cleanly leaving no
// bus segment behind.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "focrt/can/sim_bus.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/test/child_process.hpp"
#include "focrt/test/own_roudi.hpp"

namespace {

using Child = focrt::test::ChildProcess;

std::string write_deployment(const std::string& robot) {
  std::string yaml = focrt::test::read_file(std::string(FOCRT_SOURCE_DIR) + "/config/sim_single_motor.yaml");
  yaml = std::regex_replace(yaml, std::regex("\nrobot: [a-z0-9_-]+"), "\nrobot: " + robot);
  const std::string path = "/tmp/focrt_tp_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << yaml;
  return path;
}

bool bus_segment_exists(const std::string& robot) {
  DIR* d = opendir("/dev/shm");
  if (d == nullptr) return false;
  bool found = false;
  const std::string prefix = "focrt-can-" + robot;
  while (dirent* e = readdir(d)) {
    if (std::string(e->d_name).rfind(prefix, 0) == 0) found = true;
  }
  closedir(d);
  return found;
}

// "MOTOR 1 mode 10 ... position 0.49" -> the number after `key`.
double field(const std::string& out, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("MOTOR 1 .*" + key + " (-?[0-9.]+)"))) return -1e9;
  return std::stod(m[1]);
}

}  // namespace

TEST(TransportProcess, CommandsMoveTheSimulatedMotorDiagnosticsReachItAndSigtermLeavesItStopped) {
  std::optional<focrt::ipc::RoudiProcess> roudi;
  focrt::test::start_own_roudi(roudi, FOCRT_SOURCE_DIR "/config/roudi.toml");
  if (!roudi) return;

  const std::string robot = "tpint" + std::to_string(getpid());
  const std::string deployment = write_deployment(robot);
  const std::string tag = std::to_string(getpid());
  {
    Child sim({FOCRT_MOTOR_SIM_BINARY, "--deployment", deployment}, "/tmp/focrt_tp_sim_" + tag);
    ASSERT_TRUE(sim.ok());
    ASSERT_TRUE(sim.wait_for_text("running robot", 15.0)) << sim.output();
    Child transport({FOCRT_TRANSPORT_BINARY, "--deployment", deployment}, "/tmp/focrt_tp_tr_" + tag);
    ASSERT_TRUE(transport.ok());
    ASSERT_TRUE(transport.wait_for_text("running robot", 15.0)) << transport.output();

    // Diagnostic proxy: the firmware console answers through the transport.
    Child diag({FOCRT_TRANSPORT_PROBE, robot, "diag", "1", "conf get servo.default_timeout_s"},
               "/tmp/focrt_tp_diag_" + tag);
    ASSERT_EQ(diag.wait_exit(15.0), 0) << diag.output() << transport.output();
    EXPECT_NE(diag.output().find("DIAG result 0 ok 1 text [0.1"), std::string::npos) << diag.output();

    // A supervisor stand-in holds the joint at 0.5 rad for 1.5 s.
    Child hold({FOCRT_TRANSPORT_PROBE, robot, "hold", "1", "0.5", "1.5"}, "/tmp/focrt_tp_hold_" + tag);
    ASSERT_EQ(hold.wait_exit(20.0), 0) << hold.output();
    const std::string h = hold.output();
    EXPECT_EQ(field(h, "mode"), 10.0) << h;
    EXPECT_NEAR(field(h, "position"), 0.5, 0.05) << h;
    EXPECT_EQ(field(h, "stale"), 0.0) << h;
    // The simulator's truth (SimTruth) agrees with what the encoder reported through the transport.
    std::smatch truth;
    ASSERT_TRUE(std::regex_search(h, truth, std::regex("TRUTH 1 position (-?[0-9.]+)"))) << h;
    EXPECT_NEAR(std::stod(truth[1]), field(h, "position"), 0.01) << h;

    // No more commands: the transport only queries, so the firmware watchdog (0.05 s) ends position mode.
    Child watch({FOCRT_TRANSPORT_PROBE, robot, "watch", "0.4"}, "/tmp/focrt_tp_watch_" + tag);
    ASSERT_EQ(watch.wait_exit(20.0), 0) << watch.output();
    EXPECT_EQ(field(watch.output(), "mode"), 11.0) << watch.output();

    transport.signal(SIGTERM);
    EXPECT_EQ(transport.wait_exit(10.0), 0) << transport.output();
    EXPECT_NE(transport.output().find("stopped 1/1 motors"), std::string::npos) << transport.output();
    EXPECT_NE(transport.output().find("malformed 0"), std::string::npos) << transport.output();
    sim.signal(SIGTERM);
    EXPECT_EQ(sim.wait_exit(10.0), 0) << sim.output();
    EXPECT_NE(sim.output().find("simulated"), std::string::npos) << sim.output();
  }
  EXPECT_FALSE(bus_segment_exists(robot));
  std::remove(deployment.c_str());
  EXPECT_TRUE(roudi->stop());
}

TEST(TransportProcess, FailsClearlyWhenTheSimulatedBusIsMissing) {
  const std::string robot = "tpnobus" + std::to_string(getpid());
  const std::string deployment = write_deployment(robot);
  Child transport({FOCRT_TRANSPORT_BINARY, "--deployment", deployment, "--bus-wait", "0.2"},
                  "/tmp/focrt_tp_nobus_" + std::to_string(getpid()));
  ASSERT_TRUE(transport.ok());
  EXPECT_EQ(transport.wait_exit(10.0), 1) << transport.output();
  EXPECT_NE(transport.output().find("is focrt-motor-sim running?"), std::string::npos) << transport.output();
  std::remove(deployment.c_str());
}

TEST(MotorSimProcess, RefusesToStartASecondSimulatorOnTheSameBuses) {
  const std::string robot = "tpdup" + std::to_string(getpid());
  const std::string deployment = write_deployment(robot);
  const std::string tag = std::to_string(getpid());
  Child first({FOCRT_MOTOR_SIM_BINARY, "--deployment", deployment, "--no-ipc"}, "/tmp/focrt_tp_dup1_" + tag);
  ASSERT_TRUE(first.wait_for_text("running robot", 15.0)) << first.output();
  Child second({FOCRT_MOTOR_SIM_BINARY, "--deployment", deployment, "--no-ipc"}, "/tmp/focrt_tp_dup2_" + tag);
  EXPECT_EQ(second.wait_exit(10.0), 1) << second.output();
  EXPECT_NE(second.output().find("another focrt-motor-sim"), std::string::npos) << second.output();
  first.signal(SIGTERM);
  EXPECT_EQ(first.wait_exit(10.0), 0) << first.output();
  EXPECT_FALSE(bus_segment_exists(robot));
  std::remove(deployment.c_str());
}
