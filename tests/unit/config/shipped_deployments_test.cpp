// Every deployment shipped in config/ loads cleanly, and the documentation lists every key.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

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

TEST(ShippedDeployments, SetpointInputIsOffInEveryShippedDeploymentAndByDefault) {
  EXPECT_FALSE(TelemetryConfig{}.setpoints_enabled);
  for (const char* name : {"sim_single_motor.yaml", "sim_leg.yaml", "sim_quadruped.yaml"}) {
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
  std::ifstream in(std::string(FOCRT_DOCS_DIR) + "/host-runtime.md");
  ASSERT_TRUE(in) << "docs/host-runtime.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(deployment_schema_markdown()), std::string::npos)
      << "docs/host-runtime.md is out of date: paste the output of deployment_schema_markdown() "
         "(tests/unit/config prints it with --gtest_also_run_disabled_tests --gtest_filter=*Print*)";
}

TEST(ShippedDeployments, DISABLED_PrintSchemaMarkdown) {
  std::cout << deployment_schema_markdown();
}

}  // namespace
}  // namespace focrt::config
