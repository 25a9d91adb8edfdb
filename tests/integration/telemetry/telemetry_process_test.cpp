// The real focrt-telemetry binary between shared memory and DDS: a 1 kHz MotorStates stream published into
// shared memory (iceoryx and its observer ring) reaches a DDS subscriber in another process whole and in
// order, the process runs at the process-table priority (below the RT processes), and SIGTERM ends it
// cleanly. Starts its own RouDi.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "focrt/ipc/runtime.hpp"
#include "focrt/test/child_process.hpp"
#include "focrt/test/own_roudi.hpp"

namespace {

using Child = focrt::test::ChildProcess;

constexpr int kDomain = 51;

// sim_quadruped.yaml with this test's robot name, DDS domain and the shipped loopback Cyclone file.
std::string write_deployment(const std::string& robot) {
  std::string yaml = focrt::test::read_file(std::string(FOCRT_SOURCE_DIR) + "/config/sim_quadruped.yaml");
  yaml = std::regex_replace(yaml, std::regex("\nrobot: [a-z0-9_-]+"), "\nrobot: " + robot);
  yaml = std::regex_replace(yaml, std::regex("domain_id: [0-9]+"), "domain_id: " + std::to_string(kDomain));
  yaml = std::regex_replace(yaml, std::regex("cyclonedds_config: [^\n]+"),
                            std::string("cyclonedds_config: ") + FOCRT_SOURCE_DIR + "/config/cyclonedds.xml");
  yaml = std::regex_replace(yaml, std::regex("motor_states_hz: [0-9.]+"), "motor_states_hz: 1000.0");
  const std::string path = "/tmp/focrt_tel_proc_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << yaml;
  return path;
}

}  // namespace

TEST(TelemetryProcess, BridgesAOneKilohertzShmStreamToADdsSubscriberWholeAndStopsOnSigterm) {
  std::optional<focrt::ipc::RoudiProcess> roudi;
  focrt::test::start_own_roudi(roudi, FOCRT_SOURCE_DIR "/config/roudi.toml");
  if (!roudi) return;

  const std::string robot = "telproc" + std::to_string(getpid());
  const std::string deployment = write_deployment(robot);
  const std::string pid = std::to_string(getpid());
  Child bridge({FOCRT_TELEMETRY_BINARY, deployment, "--duration", "60"}, "/tmp/focrt_tel_proc_bridge_" + pid);
  ASSERT_TRUE(bridge.ok());
  constexpr int kSamples = 3000;
  Child sub(
      {FOCRT_TELEMETRY_SUBSCRIBER, "seq", std::to_string(kDomain), robot, std::to_string(kSamples), "30"},
      "/tmp/focrt_tel_proc_sub_" + pid);
  ASSERT_TRUE(sub.ok());
  ASSERT_TRUE(bridge.wait_for_text("bridging robot", 15.0)) << bridge.output();
  ASSERT_TRUE(sub.wait_for_text("MATCHED", 15.0)) << sub.output();
  // The process table puts focrt-telemetry on SCHED_OTHER: check the running process.
  EXPECT_EQ(sched_getscheduler(bridge.pid()), SCHED_OTHER);

  // The shared-memory publisher is a separate process: stopping RouDi signals every process registered with
  // it, and this test process must outlive RouDi.
  std::vector<std::string> cmd{FOCRT_SHM_PUBLISHER, robot, std::to_string(kSamples)};
  if (access("/usr/bin/chrt", X_OK) == 0 && std::system("/usr/bin/chrt -f 60 true") == 0) {
    cmd.insert(cmd.begin(), {"/usr/bin/chrt", "-f", "60"});
  }
  Child pub(cmd, "/tmp/focrt_tel_proc_pub_" + pid);
  ASSERT_TRUE(pub.ok());
  EXPECT_EQ(pub.wait_exit(30.0), 0) << pub.output();
  if (pub.output().find("PUBLISHED") != std::string::npos) {
    std::printf("[ info ] %s", pub.output().substr(pub.output().find("PUBLISHED")).c_str());
  }
  EXPECT_EQ(sub.wait_exit(30.0), 0) << sub.output();
  EXPECT_NE(sub.output().find("RESULT received 3000 first 1 last 3000 gaps 0 out_of_order 0 duplicates 0"),
            std::string::npos)
      << sub.output();

  bridge.signal(SIGTERM);
  EXPECT_EQ(bridge.wait_exit(10.0), 0) << bridge.output();
  EXPECT_NE(
      bridge.output().find("shared-memory samples lost (overwritten in the observer rings before read): 0"),
      std::string::npos)
      << bridge.output();
  std::remove(deployment.c_str());
  EXPECT_TRUE(roudi->stop());
}

TEST(TelemetryProcess, RefusesAPriorityAtOrAboveTheRtProcesses) {
  const std::string robot = "telprio" + std::to_string(getpid());
  std::string yaml = focrt::test::read_file(write_deployment(robot));
  // As high as the transport (80): must be refused.
  yaml = std::regex_replace(yaml, std::regex("\nprocesses:\n"),
                            "\nprocesses:\n  focrt-telemetry:\n    priority: 80\n");
  const std::string path = "/tmp/focrt_tel_prio_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << yaml;
  Child bridge({FOCRT_TELEMETRY_BINARY, path}, "/tmp/focrt_tel_prio_out_" + std::to_string(getpid()));
  ASSERT_TRUE(bridge.ok());
  EXPECT_EQ(bridge.wait_exit(10.0), 1) << bridge.output();
  EXPECT_NE(bridge.output().find("not below"), std::string::npos) << bridge.output();
  std::remove(path.c_str());
}

TEST(TelemetryProcess, KillingItCostsTheShmPublisherNothing) {
  std::optional<focrt::ipc::RoudiProcess> roudi;
  focrt::test::start_own_roudi(roudi, FOCRT_SOURCE_DIR "/config/roudi.toml");
  if (!roudi) return;
  const std::string robot = "telkill" + std::to_string(getpid());
  const std::string deployment = write_deployment(robot);
  const std::string pid = std::to_string(getpid());
  Child bridge({FOCRT_TELEMETRY_BINARY, deployment, "--duration", "60"}, "/tmp/focrt_tel_kill_bridge_" + pid);
  ASSERT_TRUE(bridge.ok());
  ASSERT_TRUE(bridge.wait_for_text("bridging robot", 15.0)) << bridge.output();
  // The publisher stands in for an RT process: SCHED_FIFO 60 when this machine allows it (root), so its
  // timing reflects what the kill does rather than the machine's other load.
  std::vector<std::string> cmd{FOCRT_SHM_PUBLISHER, robot, "3000"};
  if (access("/usr/bin/chrt", X_OK) == 0 && std::system("/usr/bin/chrt -f 60 true") == 0) {
    cmd.insert(cmd.begin(), {"/usr/bin/chrt", "-f", "60"});
  }
  Child pub(cmd, "/tmp/focrt_tel_kill_pub_" + pid);
  ASSERT_TRUE(pub.ok());
  // Kill the bridge without warning a third of the way into the 3 s stream, while it holds samples.
  ASSERT_TRUE(pub.wait_for_text("PROGRESS 1000", 15.0)) << pub.output();
  bridge.signal(SIGKILL);
  EXPECT_EQ(bridge.wait_exit(5.0), 128 + SIGKILL);
  EXPECT_EQ(pub.wait_exit(30.0), 0) << pub.output();
  // Every publish succeeded; the publisher's timing is reported, not judged (a shared 2-core machine).
  EXPECT_NE(pub.output().find("PUBLISHED 3000 failures 0"), std::string::npos) << pub.output();
  std::printf("[ info ] %s", pub.output().substr(pub.output().find("PUBLISHED")).c_str());
  std::remove(deployment.c_str());
  EXPECT_TRUE(roudi->stop());
}
