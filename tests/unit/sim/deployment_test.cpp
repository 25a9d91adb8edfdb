// The rig a shipped deployment describes: motor order, buses, loads and the leg's hip and knee.
#include <gtest/gtest.h>

#include "focrt/config/deployment.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/sim/sim_rig.hpp"

namespace fs = focrt::sim;

namespace {
focrt::config::Deployment load(const char* name) {
  auto d = focrt::config::load_deployment(std::string(FOCRT_SOURCE_DIR) + "/config/" + name);
  EXPECT_TRUE(d.ok()) << d.error();
  return d.ok() ? d.value() : focrt::config::Deployment{};
}
}  // namespace

TEST(SimRigDeployment, QuadrupedPutsSixControllersOnEachBusWithTheirDirections) {
  const auto d = load("sim_quadruped.yaml");
  auto c = fs::rig_config_from(d);
  ASSERT_TRUE(c.ok()) << c.error();
  ASSERT_EQ(c->motors.size(), 12u);
  EXPECT_EQ(c->bus_count, 2u);
  int on_bus1 = 0;
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(c->motors[i].id, d.motors[i].id);
    EXPECT_EQ(c->motors[i].direction, d.motors[i].direction);
    on_bus1 += c->motors[i].bus == 1 ? 1 : 0;
  }
  EXPECT_EQ(on_bus1, 6);
  EXPECT_DOUBLE_EQ(c->pwm_rate_Hz, d.simulation.pwm_rate_hz);
}

TEST(SimRigDeployment, SingleMotorInertiaLoadAddsToTheRotor) {
  const auto d = load("sim_single_motor.yaml");
  auto c = fs::rig_config_from(d);
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->load, fs::SimLoad::kInertia);
  EXPECT_DOUBLE_EQ(c->load_inertia_kgm2, d.simulation.inertia.inertia_kgm2);
  auto rig = fs::SimRig::create(*c);
  ASSERT_TRUE(rig.ok()) << rig.error();
  const double rotor = static_cast<double>(focrt::motor::x4114_class<float>().inertia_kgm2);
  const double plant =
      static_cast<double>(rig.value()->controller(0).sil().plant().motor().params().inertia_kgm2);
  EXPECT_NEAR(plant,
              rotor + d.simulation.inertia.inertia_kgm2 / (d.motors[0].gear_ratio * d.motors[0].gear_ratio),
              1e-9);
}

TEST(SimRigDeployment, LegFindsHipAndKneeByJointName) {
  auto d = load("sim_leg.yaml");
  std::swap(d.motors[0], d.motors[1]);  // knee first: the names decide, not the order
  auto c = fs::rig_config_from(d);
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->load, fs::SimLoad::kLeg);
  EXPECT_EQ(d.motors[c->leg_motors[0]].joint, "hip");
  EXPECT_EQ(d.motors[c->leg_motors[1]].joint, "knee");
  EXPECT_EQ(c->leg.link_lengths_m, d.simulation.leg.link_lengths_m);
  auto rig = fs::SimRig::create(*c);
  ASSERT_TRUE(rig.ok()) << rig.error();
  ASSERT_TRUE(rig.value()->foot_position_m().has_value());
  EXPECT_NEAR(rig.value()->foot_position_m()->z,
              -(d.simulation.leg.link_lengths_m[0] + d.simulation.leg.link_lengths_m[1]),
              1e-12);  // starts hanging straight down
}
