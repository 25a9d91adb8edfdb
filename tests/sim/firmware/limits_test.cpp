// The remaining modes and limits against the plant: voltage-dq, zero velocity, motor.invert, the I²t peak
// budget, the thermal-model fault, flux braking. Expected values from physics and the configuration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "sim_helpers.hpp"

namespace focrt::fw::test {
namespace {

TEST(SilVoltageDq, LockedRotorCurrentIsVoltageOverResistance) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  ServoCommand<double> c;
  c.mode = Mode::kVoltageDq;
  c.v_q_V = 0.3;
  c.watchdog_timeout_s = std::numeric_limits<double>::quiet_NaN();
  sil->command(c);
  sil->run_for(0.01);  // ≫ L/R = 0.5 ms
  const double r = motor::resistance_at(rig.plant.motor, sil->plant().motor().winding_temp_C());
  EXPECT_NEAR(sil->plant().motor().state().iq_A, 0.3 / r, 0.03 * 0.3 / r);
  EXPECT_NEAR(sil->plant().motor().state().id_A, 0.0, 0.1);
}

TEST(SilZeroVelocity, DampsASpinningRotorToRest) {
  auto sil = make(x4114_rig<double>());
  auto v = position_cmd(std::numeric_limits<double>::quiet_NaN(), 20.0);
  v.accel_limit_rev_s2 = 400.0;
  sil->command(v);
  sil->run_for(0.2);
  ASSERT_GT(sil->true_velocity_rev_s(), 15.0);
  ServoCommand<double> z;
  z.mode = Mode::kZeroVelocity;
  z.watchdog_timeout_s = std::numeric_limits<double>::quiet_NaN();
  sil->command(z);
  sil->run_for(0.3);
  EXPECT_LT(std::fabs(sil->true_velocity_rev_s()), 0.05);
  EXPECT_EQ(sil->status().mode, Mode::kZeroVelocity);
}

TEST(SilInvert, InvertFlipsTheDirectionOfTorqueAndOfTheReportedPosition) {
  auto rig = x4114_rig<double>();
  rig.servo.motor_invert = true;
  auto sil = make(rig);
  const double p0 = sil->status().position_rev;
  sil->command(current_cmd(0.0, 2.0));
  sil->run_for(0.05);
  EXPECT_LT(sil->true_velocity_rev_s(), -1.0);      // the rotor turns the other way
  EXPECT_GT(sil->status().position_rev - p0, 0.0);  // but the servo reports positive motion
  EXPECT_GT(sil->status().velocity_rev_s, 1.0);
  EXPECT_NEAR(sil->status().i_q_A, 2.0, 0.2);
}

TEST(SilCurrentLimit, PeakCurrentIsAllowedForTheConfiguredTimeThenContinuous) {
  auto rig = x4114_rig<double>();
  rig.servo.max_current_A = 20.0;
  rig.servo.peak_current_A = 30.0;
  rig.servo.peak_time_s = 0.2;
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  sil->command(current_cmd(0.0, 40.0));
  sil->run_for(0.15);
  EXPECT_NEAR(sil->status().i_q_A, 30.0, 0.5);  // peak
  sil->run_for(0.1);                            // budget (30² − 20²)·0.2 s spent after 0.2 s
  EXPECT_NEAR(sil->status().i_q_A, 20.0, 0.5);  // continuous
  EXPECT_EQ(sil->status().fault, Fault::kNone);
}

TEST(SilThermalModel, DeratingHoldsTheEstimateBelowTheFaultTemperature) {
  auto rig = x4114_rig<double>();
  rig.servo.motor_thermal_capacity_J_K = 0.2;  // the model believes in a tiny winding: it heats fast
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  sil->command(current_cmd(0.0, 30.0));
  sil->run_for(1.0);  // model time constant R_th·C = 0.13 s
  const auto s = sil->status();
  EXPECT_EQ(s.fault, Fault::kNone);
  EXPECT_LT(s.temperature_C, rig.servo.derate_temperature_C);  // the sensor never saw it
  EXPECT_GT(s.motor_temperature_estimate_C, rig.servo.derate_temperature_C);
  EXPECT_LT(s.motor_temperature_estimate_C, rig.servo.fault_temperature_C);
  // Equilibrium of the model: copper loss at the derated current = (T − T_amb)/R_th.
  const double t = s.motor_temperature_estimate_C;
  const double i = rig.servo.peak_current_A * (rig.servo.fault_temperature_C - t) /
                   (rig.servo.fault_temperature_C - rig.servo.derate_temperature_C);
  const double loss = 1.5 * rig.servo.motor_resistance_ohm * i * i;
  EXPECT_NEAR(loss, (t - rig.servo.motor_ambient_C) / rig.servo.motor_thermal_resistance_K_W, 0.05 * loss);
  EXPECT_NEAR(s.i_q_A, i, 0.05 * i);
}

TEST(SilThermalModel, EstimateDeratesTheCurrentLimitBeforeTheFault) {
  auto rig = x4114_rig<double>();
  rig.servo.motor_thermal_capacity_J_K = 0.2;
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  sil->command(current_cmd(0.0, 30.0));
  bool derated = false;
  for (int n = 0; n < 40000 && sil->status().fault == Fault::kNone; ++n) {
    sil->step();
    const auto s = sil->status();
    if (s.motor_temperature_estimate_C > rig.servo.derate_temperature_C + 1.0 &&
        s.motor_temperature_estimate_C < rig.servo.fault_temperature_C - 1.0)
      derated = derated || s.current_limit_A < rig.servo.peak_current_A - 1.0;
  }
  EXPECT_TRUE(derated);
}

TEST(SilFluxBraking, BusAboveTheThresholdAddsDissipatingDCurrent) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  sil->set_vbus_V(45.0);  // between servo.flux_brake_min_voltage (44) and servo.max_voltage (46)
  sil->command(current_cmd(0.0, 2.0));
  sil->run_for(0.01);
  const auto s = sil->status();
  EXPECT_EQ(s.fault, Fault::kNone);
  const double expected = -(45.0 - rig.servo.flux_brake_min_voltage_V) / rig.servo.flux_brake_resistance_ohm;
  EXPECT_NEAR(s.i_d_ref_A, expected, 0.05 * std::fabs(expected));
  EXPECT_NEAR(sil->plant().motor().state().id_A, expected, 0.5);
}

TEST(SilPlantStepping, OneRk4SubstepMatchesFourWithinHalfAPercent) {
  auto rig = x4114_rig<double>();
  sil::SilOptions<double> one, four;
  four.substeps = 4;
  auto a = make(rig, one);
  auto b = make(rig, four);
  auto v = position_cmd(std::numeric_limits<double>::quiet_NaN(), 100.0);
  v.accel_limit_rev_s2 = 1000.0;
  a->command(v);
  b->command(v);
  a->run_for(0.3);
  b->run_for(0.3);
  EXPECT_NEAR(a->true_velocity_rev_s(), b->true_velocity_rev_s(), 0.005 * 100.0);
  EXPECT_NEAR(a->status().i_q_A, b->status().i_q_A, 0.1);
}

}  // namespace
}  // namespace focrt::fw::test

namespace focrt::fw::test {
namespace {

TEST(SilVoltageLimit, CurrentModeRunsStablyUpToTheBackEmfLimit) {
  // A free rotor under a constant current command accelerates until the back-EMF uses the whole voltage:
  // the current loop then saturates and must stay stable (no runaway of i_d, no fault).
  for (const auto& m : {motor::x4114_class<double>(), motor::gimbal_4822_class<double>()}) {
    motor::PlantConfig<double> p = sil::plant_config_for(m);
    sil::SilController<double> sil(p, sil::servo_config_for(p));
    sil.command(current_cmd(0.0, 0.8 * m.continuous_current_A));
    sil.run_for(1.0);
    const auto s = sil.status();
    EXPECT_EQ(s.fault, Fault::kNone);
    const double vmax = 0.97 * 24.0 / std::sqrt(3.0);
    const double top_rev_s = vmax / (m.flux_linkage_Wb * m.pole_pairs) / (2 * M_PI);
    EXPECT_NEAR(sil.true_velocity_rev_s(), top_rev_s, 0.05 * top_rev_s);
    EXPECT_LT(std::fabs(sil.plant().motor().state().id_A), 1.0);
  }
}

TEST(SilPwmRate, ServoRunsAtOtherPwmRates) {
  for (double rate : {15000.0, 25000.0, 60000.0}) {
    auto rig = x4114_rig<double>();
    rig.plant = sil::plant_config_for(motor::x4114_class<double>(), rate);
    rig.servo = sil::servo_config_for(rig.plant);
    rig.servo.current_bw_Hz = rate / 40.0;  // same bandwidth-to-rate ratio as the 40 kHz default
    auto sil = make(rig);
    sil->plant().motor().lock_speed(0.0);
    sil->command(current_cmd(0.0, 10.0));
    double peak = 0;
    for (std::uint32_t n = 0; n < sil->periods_for(0.01); ++n) {
      sil->step();
      peak = std::max(peak, sil->plant().motor().state().iq_A);
    }
    EXPECT_NEAR(sil->plant().motor().state().iq_A, 10.0, 0.1) << rate;
    EXPECT_LE(peak, 10.5) << rate;
  }
}

TEST(SilPwmRate, ServoConfiguredForAnotherRateThanTheTimerFaultsWithTimingViolation) {
  auto rig = x4114_rig<double>();
  rig.servo.pwm_rate_Hz = 30000.0;  // the timer (plant) runs at 40 kHz
  auto sil = make(rig);
  sil->command(current_cmd(0.0, 1.0));
  sil->step();
  EXPECT_EQ(sil->status().fault, Fault::kTimingViolation);
  EXPECT_EQ(sil->hal().applied_gates(), Gates::kOff);
}

}  // namespace
}  // namespace focrt::fw::test

namespace focrt::fw::test {
namespace {

TEST(SilFloat32, SlowVelocityCommandStillMovesFarFromTheStartPosition) {
  // float32 servo and plant, as on the MCU: after 300 rev of travel a float step is 3e-5 rev, far above
  // the 5e-7 rev per period that 0.02 rev/s adds to the setpoint.
  auto rig = x4114_rig<float>();
  auto sil = make(rig);
  auto fast = position_cmd<float>(std::numeric_limits<float>::quiet_NaN(), 100.0f);
  fast.accel_limit_rev_s2 = 1000.0f;
  sil->command(fast);
  sil->run_for(3.0f);
  ASSERT_GT(sil->status().position_rev, 250.0f);
  auto slow = position_cmd<float>(std::numeric_limits<float>::quiet_NaN(), 0.02f);
  slow.accel_limit_rev_s2 = 1000.0f;
  sil->command(slow);
  sil->run_for(0.5f);
  const float s0 = sil->status().position_rev;
  const double t0 = double(sil->true_position_rev());
  sil->run_for(1.0f);
  EXPECT_NEAR(double(sil->true_position_rev()) - t0, 0.02, 0.002);
  EXPECT_NEAR(sil->status().position_rev - s0, 0.02f, 0.002f);
  EXPECT_EQ(sil->status().fault, Fault::kNone);
}

}  // namespace
}  // namespace focrt::fw::test
