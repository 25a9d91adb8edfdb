// Every deployment shipped in config/ loads cleanly, and the documentation lists every key.
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "config_test_util.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/config/schema_doc.hpp"

namespace focrt::config {
namespace {

const std::string kDir = FOCRT_CONFIG_DIR;

TEST(ShippedDeployments, SingleMotorLoads) {
  const auto d = load_deployment(kDir + "/sim_single_motor.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->motors.size(), 1u);
  EXPECT_EQ(d->simulation.load, LoadType::kInertia);
}

TEST(ShippedDeployments, LegLoadsAsATwoJointCartesianLeg) {
  const auto d = load_deployment(kDir + "/sim_leg.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->motors.size(), 2u);
  EXPECT_EQ(d->controller.type, ControllerType::kCartesian);
  EXPECT_EQ(d->simulation.load, LoadType::kLeg);
}

TEST(ShippedDeployments, QuadrupedHasTwelveMotorsOnTwoBuses) {
  const auto d = load_deployment(kDir + "/sim_quadruped.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->motors.size(), 12u);
  ASSERT_EQ(d->buses.size(), 2u);
  int on_bus0 = 0;
  for (const auto& m : d->motors) on_bus0 += m.bus == "bus0";
  EXPECT_EQ(on_bus0, 6);
  EXPECT_EQ(d->controller.joint.targets.size(), 12u);
}

// Wired as a Pi + pi3hat quadruped: four SocketCAN buses can0..can3, one leg (hip abduction, hip, knee) of
// three controllers on each, ids 1-3 on the first port and so on; every joint has a target inside its
// limits, and the command path runs at one rate.
TEST(ShippedDeployments, SocketcanQuadrupedHasThreeMotorsOnEachOfFourBuses) {
  const auto d = load_deployment(kDir + "/quadruped_socketcan.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  ASSERT_EQ(d->buses.size(), 4u);
  ASSERT_EQ(d->motors.size(), 12u);
  for (std::size_t b = 0; b < 4; ++b) {
    EXPECT_EQ(d->buses[b].type, BusType::kSocketcan);
    EXPECT_EQ(d->buses[b].interface, "can" + std::to_string(b));
  }
  const char* kJoints[] = {"hip_abd", "hip", "knee"};
  for (std::size_t i = 0; i < 12; ++i) {
    const MotorConfig& m = d->motors[i];
    EXPECT_EQ(m.id, static_cast<int>(i) + 1);
    EXPECT_EQ(m.bus, d->buses[i / 3].name) << m.joint;
    const std::string suffix = std::string("_") + kJoints[i % 3];
    EXPECT_EQ(m.joint.substr(m.joint.size() - suffix.size()), suffix) << m.joint;
    const JointTarget* target = nullptr;
    for (const auto& t : d->controller.joint.targets) {
      if (t.joint == m.joint) target = &t;
    }
    ASSERT_NE(target, nullptr) << m.joint;
    EXPECT_GT(target->position_rad, m.position_min_rad) << m.joint;
    EXPECT_LT(target->position_rad, m.position_max_rad) << m.joint;
  }
  EXPECT_EQ(d->controller.output, CommandOutput::kPosition);
  EXPECT_FALSE(d->allow_non_rt);
  for (const char* p : {"focrt-can-transport", "focrt-supervisor", "focrt-impedance"}) {
    ASSERT_TRUE(d->processes.count(p)) << p;
    EXPECT_EQ(d->processes.at(p).rate_hz, d->processes.at("focrt-can-transport").rate_hz) << p;
  }
}

TEST(ShippedDeployments, SetpointInputIsOffInEveryShippedDeploymentAndByDefault) {
  EXPECT_FALSE(TelemetryConfig{}.setpoints_enabled);
  for (const char* name :
       {"sim_single_motor.yaml", "sim_leg.yaml", "sim_quadruped.yaml", "quadruped_socketcan.yaml"}) {
    const auto d = load_deployment(kDir + "/" + name);
    ASSERT_TRUE(d.ok()) << d.error();
    EXPECT_FALSE(d->telemetry.setpoints_enabled) << name;
  }
}

TEST(ShippedDeployments, SchemaDocumentationListsEveryKeyOnce) {
  Deployment d;
  SchemaDoc doc;
  doc.document(d);
  std::set<std::string> paths;
  for (const SchemaRow& r : doc.rows()) EXPECT_TRUE(paths.insert(r.path).second) << r.path;
  EXPECT_TRUE(paths.count("motors[].gear_ratio"));
  EXPECT_TRUE(paths.count("processes.<name>.priority"));
  EXPECT_TRUE(paths.count("controller.cartesian.trajectory.radius_m"));
}

TEST(ShippedDeployments, HostRuntimeDocCarriesTheGeneratedSchemaTable) {
  test::expect_doc_carries("host-runtime.md", deployment_schema_markdown(),
                           "the output of deployment_schema_markdown() (tests/unit/config prints it with "
                           "--gtest_also_run_disabled_tests "
                           "--gtest_filter=*Print*)");
}

TEST(ShippedDeployments, DISABLED_PrintSchemaMarkdown) {
  std::cout << deployment_schema_markdown();
}

}  // namespace
}  // namespace focrt::config
