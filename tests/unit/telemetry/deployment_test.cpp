// From a deployment to the telemetry configuration: joints from motors (name and id: the values are in
// joint units already, so telemetry needs no direction or gear ratio),
// rates, the Cyclone file (used when present, loopback fallback with a warning when not), and the rule
// that focrt-telemetry never runs at or above an RT process's priority.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "focrt/telemetry/deployment.hpp"

namespace ft = focrt::telemetry;

namespace {

std::string shipped(const char* name) {
  std::ifstream f(std::string(FOCRT_SOURCE_DIR) + "/config/" + name);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

focrt::config::Deployment load(const std::string& yaml) {
  auto d = focrt::config::load_deployment_from_string(yaml, "test.yaml");
  EXPECT_TRUE(d.ok()) << d.error();
  return d.ok() ? *d : focrt::config::Deployment{};
}

}  // namespace

TEST(TelemetryDeployment, JointsComeFromEveryMotorWithItsName) {
  const auto d = load(shipped("sim_quadruped.yaml"));
  const auto joints = ft::joints_from(d);
  ASSERT_EQ(joints.size(), d.motors.size());
  for (std::size_t i = 0; i < joints.size(); ++i) {
    EXPECT_EQ(joints[i].joint_name, d.motors[i].joint);
    EXPECT_EQ(joints[i].motor_id, d.motors[i].id);
  }
}

TEST(TelemetryDeployment, RatesDomainAndRobotCarryOver) {
  std::string yaml = shipped("sim_quadruped.yaml");
  yaml = std::regex_replace(yaml, std::regex("domain_id: [0-9]+"), "domain_id: 17");
  yaml = std::regex_replace(yaml, std::regex("motor_states_hz: [0-9.]+"), "motor_states_hz: 250.0");
  const auto d = load(yaml);
  const ft::BridgeConfig c = ft::bridge_config_from(d);
  EXPECT_EQ(c.robot, d.robot);
  EXPECT_EQ(c.dds.domain_id, 17u);
  EXPECT_EQ(c.motor_states_hz, 250.0);
  EXPECT_EQ(c.joint_states_hz, 250.0);  // joint_states follows motor_states
  EXPECT_EQ(c.supervisor_status_hz, d.telemetry.rates.supervisor_status_hz);
  EXPECT_EQ(c.loop_stats_hz, d.telemetry.rates.loop_stats_hz);
  EXPECT_FALSE(c.setpoints_enabled);
}

TEST(TelemetryDeployment, ExistingCycloneFileIsPassedAsFileUri) {
  std::string yaml = shipped("sim_leg.yaml");
  yaml = std::regex_replace(yaml, std::regex("cyclonedds_config: [^\n]+"),
                            std::string("cyclonedds_config: ") + FOCRT_SOURCE_DIR + "/config/cyclonedds.xml");
  std::string warning;
  const auto c = ft::dds_config_from(load(yaml), &warning);
  EXPECT_EQ(c.cyclone_config_override, std::string("file://") + FOCRT_SOURCE_DIR + "/config/cyclonedds.xml");
  EXPECT_TRUE(warning.empty()) << warning;
}

TEST(TelemetryDeployment, MissingCycloneFileFallsBackToLoopbackWithAWarning) {
  std::string yaml = shipped("sim_leg.yaml");
  yaml = std::regex_replace(yaml, std::regex("cyclonedds_config: [^\n]+"),
                            "cyclonedds_config: /no/such/file.xml");
  std::string warning;
  const auto c = ft::dds_config_from(load(yaml), &warning);
  EXPECT_TRUE(c.cyclone_config_override.empty());
  EXPECT_EQ(c.interfaces, std::vector<std::string>{"lo"});
  EXPECT_FALSE(c.allow_multicast);
  EXPECT_NE(warning.find("/no/such/file.xml"), std::string::npos);
}

TEST(TelemetryDeployment, DefaultSchedulingIsBelowTheRtProcesses) {
  EXPECT_FALSE(ft::telemetry_priority_problem(load(shipped("sim_quadruped.yaml"))).has_value());
}

TEST(TelemetryDeployment, FifoPriorityBelowTheControllerIsAccepted) {
  std::string yaml = shipped("sim_quadruped.yaml");
  yaml = std::regex_replace(yaml, std::regex("\nprocesses:\n"),
                            "\nprocesses:\n  focrt-telemetry:\n    priority: 10\n");
  EXPECT_FALSE(ft::telemetry_priority_problem(load(yaml)).has_value());
}

TEST(TelemetryDeployment, PriorityEqualToTheControllerIsRefused) {
  std::string yaml = shipped("sim_quadruped.yaml");
  const auto base = load(yaml);
  const int controller = focrt::config::effective_process_rt(base, "focrt-impedance")->priority;
  yaml = std::regex_replace(
      yaml, std::regex("\nprocesses:\n"),
      "\nprocesses:\n  focrt-telemetry:\n    priority: " + std::to_string(controller) + "\n");
  const auto problem = ft::telemetry_priority_problem(load(yaml));
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->find("focrt-impedance"), std::string::npos) << *problem;
}
