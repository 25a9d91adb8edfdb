// Bad deployments: each problem is reported with file, line, column and key path, all at once.
#include "focrt/config/deployment.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config_test_util.hpp"

namespace focrt::config {
namespace {

using test::lines;
using test::replace;
using test::where;

// A small valid deployment; tests replace one line to make it bad.
const std::string kGood = test::kDeploymentHead + R"(  - id: 2
    bus: bus0
    joint: b
    gear_ratio: 2.0
)";

TEST(Deployment, MinimalDeploymentLoadsWithDefaults) {
  const auto d = load_deployment_from_string(kGood, "good.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->robot, "test");
  ASSERT_EQ(d->motors.size(), 2u);
  EXPECT_EQ(d->motors[1].gear_ratio, 2.0);
  EXPECT_EQ(d->motors[0].gear_ratio, 1.0);  // in-class default
  EXPECT_EQ(d->buses[0].interface, "test-bus0");
}

TEST(Deployment, WrongTypeNamesFileLineColumnAndKeyPath) {
  const std::string text = replace(kGood, "gear_ratio: 2.0", "gear_ratio: abc");
  const auto d = load_deployment_from_string(text, "config/sim_leg.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(), "config/sim_leg.yaml:" + where(text, "abc") +
                           ": motors[1].gear_ratio: expected a number, got \"abc\"");
}

TEST(Deployment, QuotedNumberIsAStringNotANumber) {
  const std::string text = replace(kGood, "gear_ratio: 2.0", "gear_ratio: \"2.0\"");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find("x.yaml:" + where(text, "\"2.0\"") + ": motors[1].gear_ratio: expected a number"),
            std::string::npos)
      << d.error();
}

TEST(Deployment, OutOfRangeValueNamesTheLimit) {
  const std::string text = replace(kGood, "id: 2", "id: 200");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(), "x.yaml:" + where(text, "200") + ": motors[1].id: 200 is above the maximum 126");
}

TEST(Deployment, UnknownKeyIsAnErrorListingTheKnownKeys) {
  const std::string text = replace(kGood, "gear_ratio: 2.0", "gear_ration: 2.0");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  const std::string prefix =
      "x.yaml:" + where(text, "gear_ration") + ": motors[1].gear_ration: unknown key 'gear_ration'";
  EXPECT_EQ(d.error().rfind(prefix, 0), 0u) << d.error();
  EXPECT_NE(d.error().find("gear_ratio"), std::string::npos);
}

TEST(Deployment, UnknownTopLevelKeyIsAnError) {
  const std::string text = kGood + "colour: blue\n";
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().rfind("x.yaml:" + where(text, "colour") + ": colour: unknown key 'colour'", 0), 0u)
      << d.error();
}

TEST(Deployment, DuplicateMotorIdPointsAtTheSecondUse) {
  const std::string text = replace(kGood, "id: 2", "id: 1");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  // The second "id: 1" is the duplicate.
  const std::size_t first = text.find("id: 1");
  const std::size_t second = text.find("id: 1", first + 1);
  const std::string loc = where(text.substr(0, second) + "@", "@");
  const std::string pos = std::to_string(std::stoi(loc.substr(0, loc.find(':')))) + ":" +
                          std::to_string(std::stoi(loc.substr(loc.find(':') + 1)) + 4);
  EXPECT_EQ(d.error(), "x.yaml:" + pos +
                           ": motors[1].id: duplicate motor id 1 (already used by motors[0] at line " +
                           where(text, "id: 1").substr(0, where(text, "id: 1").find(':')) + ")");
}

TEST(Deployment, DuplicateYamlKeyIsAnError) {
  const std::string text = replace(kGood, "    joint: b\n", "    joint: b\n    joint: c\n");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find("x.yaml:" + where(text, "joint: c") + ": motors[1].joint: duplicate key 'joint'"),
            std::string::npos)
      << d.error();
}

TEST(Deployment, MotorOnAnUndefinedBusIsAnError) {
  const std::string text = replace(kGood, "    bus: bus0\n    joint: b", "    bus: bus9\n    joint: b");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(),
            "x.yaml:" + where(text, "bus9") + ": motors[1].bus: no bus named \"bus9\" (buses: bus0)");
}

TEST(Deployment, UnknownFirmwareKeyIsAnError) {
  const std::string text = kGood + "    firmware:\n      servo.pid_dq.kp: 0.5\n      servo.warp_drive: 1\n";
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(
      d.error().rfind("x.yaml:" + where(text, "servo.warp_drive") +
                          ": motors[1].firmware.servo.warp_drive: unknown firmware key 'servo.warp_drive'",
                      0),
      0u)
      << d.error();
}

TEST(Deployment, FirmwareValueOutsideTheFirmwareRangeIsAnError) {
  const std::string text = kGood + "    firmware:\n      servo.pwm_rate_hz: 100000\n";
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(), "x.yaml:" + where(text, "100000") +
                           ": motors[1].firmware.servo.pwm_rate_hz: 100000 Hz is outside 15000 .. 60000 Hz");
}

TEST(Deployment, FirmwareValuesAreTypedFieldsAndKeptInFileOrder) {
  const std::string text = kGood + "    firmware:\n      servo.pid_dq.kp: 0.5\n      motor.invert: true\n" +
                           "      encoder.cpr: 4096\n      servo.max_current_A: 12.5\n";
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  const FirmwareConfig& fw = d->motors[1].firmware;
  EXPECT_EQ(fw.values.pid_dq_kp_V_A, 0.5);
  EXPECT_TRUE(fw.values.motor_invert);
  EXPECT_EQ(fw.values.encoder_cpr, 4096u);
  EXPECT_EQ(fw.values.max_current_A, 12.5);
  // What is not set keeps the firmware's default (fw/config.hpp: servo.pid_position.kp 10).
  EXPECT_EQ(fw.values.pid_position_kp_Nm_rev, 10.0);
  const auto set = fw.settings();
  ASSERT_EQ(set.size(), 4u);
  EXPECT_EQ(set[0].key->key, "servo.pid_dq.kp");
  EXPECT_EQ(set[0].value, 0.5);
  EXPECT_EQ(set[1].key->key, "motor.invert");
  EXPECT_EQ(set[1].value, 1.0);
  EXPECT_EQ(set[2].key->key, "encoder.cpr");
  EXPECT_EQ(set[2].value, 4096.0);
  EXPECT_EQ(set[3].key->key, "servo.max_current_A");
  EXPECT_EQ(set[3].value, 12.5);
  EXPECT_TRUE(d->motors[0].firmware.empty());
}

// sim_preset takes only the names of libs/motor's preset table (focrt-fw-sim's old spelling x4114 is not
// one).
TEST(Deployment, UnknownSimPresetIsAnErrorNamingTheChoices) {
  const std::string text =
      replace(kGood, "    gear_ratio: 2.0\n", "    gear_ratio: 2.0\n    sim_preset: x4114\n");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().rfind("x.yaml:" + where(text, "x4114") + ": motors[1].sim_preset: ", 0), 0u)
      << d.error();
  EXPECT_NE(d.error().find("x4114_class"), std::string::npos) << d.error();
}

TEST(Deployment, MissingRequiredKeyNamesTheMapping) {
  const std::string text = replace(kGood, "    joint: a\n", "");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  // Reported at the start of the motor's mapping ("id: 1" is its first key).
  EXPECT_EQ(d.error(), "x.yaml:" + where(text, "id: 1") + ": motors[0].joint: missing required key 'joint'");
}

TEST(Deployment, WrongEnumValueListsTheChoices) {
  const std::string text = replace(kGood, "type: sim", "type: ethercat");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(), "x.yaml:" + where(text, "ethercat") +
                           ": buses[0].type: \"ethercat\" is not one of: sim, socketcan");
}

TEST(Deployment, UnknownProcessNameIsAnError) {
  const std::string text = kGood + "processes:\n  focrt-warp:\n    priority: 10\n";
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(
      d.error().rfind(
          "x.yaml:" + where(text, "focrt-warp") + ": processes.focrt-warp: unknown key 'focrt-warp'", 0),
      0u)
      << d.error();
}

TEST(Deployment, ProcessOverrideReplacesOnlyTheGivenFields) {
  const std::string text = kGood + "processes:\n  focrt-impedance:\n    priority: 42\n    cpu: 0\n";
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  const auto table = rt::find_process_rt("focrt-impedance");
  const auto eff = effective_process_rt(*d, "focrt-impedance");
  ASSERT_TRUE(table && eff);
  EXPECT_EQ(eff->priority, 42);
  EXPECT_EQ(eff->cpu, 0);
  EXPECT_EQ(eff->rate_hz, table->rate_hz);
  const auto untouched = effective_process_rt(*d, "focrt-can-transport");
  EXPECT_EQ(untouched->priority, rt::find_process_rt("focrt-can-transport")->priority);
  const auto rtc = rt_config_for(*d, "focrt-impedance");
  ASSERT_TRUE(rtc);
  EXPECT_EQ(rtc->priority, 42);
  EXPECT_EQ(rtc->policy, rt::SchedPolicy::kFifo);
}

TEST(Deployment, Priority99IsRejectedInAnOverride) {
  const std::string text = kGood + "processes:\n  focrt-impedance:\n    priority: 99\n";
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(), "x.yaml:" + where(text, "99") +
                           ": processes.focrt-impedance.priority: 99 is above the maximum 98");
}

TEST(Deployment, EveryProblemIsListedAtOnceInFileOrder) {
  std::string text = replace(kGood, "id: 2", "id: 0");
  text = replace(text, "gear_ratio: 2.0", "gear_ratio: fast");
  text = replace(text, "type: sim", "type: sim\n    colour: red");
  const auto d = load_deployment_from_string(text, "x.yaml");
  ASSERT_FALSE(d.ok());
  const auto l = lines(d.error());
  ASSERT_EQ(l.size(), 3u) << d.error();
  EXPECT_EQ(l[0].rfind("x.yaml:" + where(text, "colour") + ": buses[0].colour: unknown key", 0), 0u) << l[0];
  EXPECT_EQ(l[1], "x.yaml:" + where(text, "0\n    bus") + ": motors[1].id: 0 is below the minimum 1");
  EXPECT_EQ(l[2],
            "x.yaml:" + where(text, "fast") + ": motors[1].gear_ratio: expected a number, got \"fast\"");
}

TEST(Deployment, YamlSyntaxErrorNamesLineAndColumn) {
  const std::string text = "robot: test\nbuses: [ {name: bus0\nmotors: []\n";
  const auto d = load_deployment_from_string(text, "broken.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().rfind("broken.yaml:", 0), 0u) << d.error();
  EXPECT_NE(d.error().find("YAML syntax error"), std::string::npos) << d.error();
  // The line number is where the parser gave up, which is inside the file.
  const int line = std::stoi(d.error().substr(std::string("broken.yaml:").size()));
  EXPECT_GE(line, 2);
  EXPECT_LE(line, 4);
}

TEST(Deployment, MissingFileIsAClearError) {
  const auto d = load_deployment("/nonexistent/dir/robot.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(),
            "/nonexistent/dir/robot.yaml: cannot open the deployment file (No such file or directory)");
}

TEST(Deployment, CartesianControllerNeedsExactlyTwoMotors) {
  const std::string text =
      kGood + "controller:\n  type: cartesian\n" + "  joint:\n    targets:\n      - joint: a\n";
  std::string three =
      replace(text, "    gear_ratio: 2.0\n", "    gear_ratio: 2.0\n  - id: 3\n    bus: bus0\n    joint: c\n");
  const auto d = load_deployment_from_string(three, "x.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(
      d.error().rfind("x.yaml:" + where(three, "cartesian") + ": controller.type: a cartesian controller", 0),
      0u)
      << d.error();
}

}  // namespace
}  // namespace focrt::config
