// MotorPlant composition and its fault-injection knobs.
#include "focrt/motor/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "focrt/motor/presets.hpp"

namespace fm = focrt::motor;

namespace {
fm::PlantConfig<double> config() {
  fm::PlantConfig<double> c;
  c.motor = fm::x4114_class<double>();
  c.current_adc.full_scale_A = 60.0;
  return c;
}
}  // namespace

TEST(MotorPlant, CountsPeriodsAndTime) {
  fm::MotorPlant<double> plant(config());
  for (int k = 0; k < 40; ++k) plant.step_pwm_period({0.5, 0.5, 0.5}, fm::GateState::kEnabled, 24.0, 0.0);
  EXPECT_EQ(plant.period_count(), 40u);
  EXPECT_NEAR(plant.time_s(), 1e-3, 1e-15);
}

TEST(MotorPlant, SampledCurrentsAreTheMotorCurrentsAtThePeriodBoundary) {
  fm::MotorPlant<double> plant(config());
  for (int k = 0; k < 40; ++k) plant.step_pwm_period({0.52, 0.49, 0.49}, fm::GateState::kEnabled, 24.0, 0.0);
  const auto i = plant.motor().current_abc();
  const auto s = plant.sample_currents();
  const double lsb = plant.current_adc().amps_per_count();
  EXPECT_GT(std::fabs(i.a), 1.0);
  EXPECT_NEAR(s.current_A.a, i.a, 0.5 * lsb);
  EXPECT_NEAR(s.current_A.b, i.b, 0.5 * lsb);
  EXPECT_NEAR(s.current_A.c, i.c, 0.5 * lsb);
}

TEST(MotorPlant, BusOverrideIsWhatTheInverterAndTheSensorSee) {
  fm::MotorPlant<double> plant(config());
  plant.override_bus_voltage(12.0);
  const auto out = plant.step_pwm_period({1.0, 0.0, 0.0}, fm::GateState::kEnabled, 24.0, 0.0);
  EXPECT_DOUBLE_EQ(out.pole_V.a, 12.0);
  EXPECT_NEAR(plant.sample_bus_voltage().voltage_V, 12.0, 60.0 / 4096.0);
  plant.override_bus_voltage(std::nullopt);
  EXPECT_DOUBLE_EQ(plant.step_pwm_period({1.0, 0.0, 0.0}, fm::GateState::kEnabled, 24.0, 0.0).pole_V.a, 24.0);
}

TEST(MotorPlant, PhaseShortAddsLegCurrentFromThePoleVoltageDifference) {
  fm::MotorPlant<double> plant(config());
  plant.inject_phase_short(0, 1, 0.05);
  plant.step_pwm_period({0.5, 0.45, 0.5}, fm::GateState::kEnabled, 24.0, 0.0);
  const double i_sc = 0.05 * 24.0 / 0.05;  // 24 A from a 5 % duty difference
  const auto motor_i = plant.motor().current_abc();
  const auto s = plant.sample_currents();
  const double lsb = plant.current_adc().amps_per_count();
  EXPECT_NEAR(s.current_A.a, motor_i.a + i_sc, lsb);
  EXPECT_NEAR(s.current_A.b, motor_i.b - i_sc, lsb);
  EXPECT_NEAR(s.current_A.c, motor_i.c, lsb);
  plant.clear_phase_short();
  const auto clean = plant.sample_currents();
  EXPECT_NEAR(clean.current_A.a, motor_i.a, lsb);
}

TEST(MotorPlant, CurrentMeasurementFaultScalesAndOffsetsTheReading) {
  fm::MotorPlant<double> plant(config());
  for (int k = 0; k < 40; ++k) plant.step_pwm_period({0.52, 0.49, 0.49}, fm::GateState::kEnabled, 24.0, 0.0);
  const auto i = plant.motor().current_abc();
  plant.set_current_measurement_fault({3.0, 1.0, 1.0}, {0.0, 5.0, 0.0});
  const auto s = plant.sample_currents();
  const double lsb = plant.current_adc().amps_per_count();
  EXPECT_NEAR(s.current_A.a, 3.0 * i.a, lsb);
  EXPECT_NEAR(s.current_A.b, i.b + 5.0, lsb);
}

TEST(MotorPlant, HotStartAndAmbientSetTheWindingTemperatureAndResistance) {
  fm::MotorPlant<double> plant(config());
  plant.set_ambient_C(40.0);
  plant.set_winding_temp_C(90.0);
  EXPECT_NEAR(plant.sample_winding_temp_C(), 90.0, 0.05);
  const auto& p = plant.config().motor;
  EXPECT_NEAR(plant.motor().resistance_ohm(), p.resistance_ohm * (1.0 + 0.00393 * 65.0), 1e-12);
  // With no current the winding cools towards the new ambient.
  for (int k = 0; k < 400; ++k) plant.step_pwm_period({0.5, 0.5, 0.5}, fm::GateState::kEnabled, 24.0, 0.0);
  EXPECT_LT(plant.motor().winding_temp_C(), 90.0);
  EXPECT_GT(plant.motor().winding_temp_C(), 40.0);
}

TEST(MotorPlant, EncoderReadsTheRotorAngleThroughItsFaults) {
  auto c = config();
  c.encoder.counts_per_rev = 1 << 14;
  fm::MotorPlant<double> plant(c);
  auto s = plant.motor().state();
  s.theta_mech_rad = 1.0;
  plant.motor().set_state(s);
  EXPECT_NEAR(plant.sample_encoder().angle_mech_rad, 1.0, 2.0 * 3.1416 / (1 << 14));
  plant.encoder().lose_signal(true);
  EXPECT_FALSE(plant.sample_encoder().valid);
}
