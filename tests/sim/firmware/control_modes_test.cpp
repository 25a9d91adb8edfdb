// Closed-loop behaviour of every control mode against the libs/motor plant, in simulated time
// (ISR periods). Expected values come from the physics and the configured gains, not from the code's output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "sim_helpers.hpp"

namespace focrt::fw::test {
namespace {

constexpr double kPi = std::numbers::pi;

// Amplitude of the plant's true iq at frequency f while iq_ref = A·sin(2πft) is commanded every period
// (lock-in over whole cycles after the transient).
double iq_gain_at(double f_Hz, double bw_Hz) {
  auto rig = x4114_rig<double>();
  rig.servo.current_bw_Hz = bw_Hz;
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  const double A = 5.0, fs = 40000.0;
  const int settle = int(4 * fs / f_Hz), window = int(std::round(20 * fs / f_Hz));
  double si = 0, co = 0, sr = 0, cr = 0;
  for (int n = 0; n < settle + window; ++n) {
    const double t = n / fs;
    const double ref = A * std::sin(2 * kPi * f_Hz * t);
    sil->command(current_cmd(0.0, ref));
    sil->step();
    if (n >= settle) {
      // The true current at the end of period n (time (n+1)/fs); the ref applied from ISR n.
      const double tm = (n + 1) / fs;
      const double iq = sil->plant().motor().state().iq_A;
      si += iq * std::sin(2 * kPi * f_Hz * tm);
      co += iq * std::cos(2 * kPi * f_Hz * tm);
      sr += ref * std::sin(2 * kPi * f_Hz * t);
      cr += ref * std::cos(2 * kPi * f_Hz * t);
    }
  }
  return std::hypot(si, co) / std::hypot(sr, cr);
}

TEST(SilCurrentMode, MeasuredBandwidthIsTheDesignedOneWithinTenPercent) {
  const double bw = 1000.0;
  double lo = 0.5 * bw, hi = 2.0 * bw;
  ASSERT_GT(iq_gain_at(lo, bw), std::sqrt(0.5));
  ASSERT_LT(iq_gain_at(hi, bw), std::sqrt(0.5));
  for (int i = 0; i < 7; ++i) {
    const double mid = std::sqrt(lo * hi);
    (iq_gain_at(mid, bw) > std::sqrt(0.5) ? lo : hi) = mid;
  }
  const double f3 = std::sqrt(lo * hi);
  EXPECT_NEAR(f3 / bw, 1.0, 0.10) << "-3 dB at " << f3 << " Hz";
  RecordProperty("f3dB_Hz", std::to_string(f3));
}

TEST(SilCurrentMode, StepOvershootsAtMostFivePercentAndSettles) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  sil->run(10);
  sil->command(current_cmd(0.0, 10.0));
  double peak = 0;
  for (int n = 0; n < 400; ++n) {  // 10 ms
    sil->step();
    peak = std::max(peak, sil->plant().motor().state().iq_A);
  }
  EXPECT_LE(peak, 10.0 * 1.05);
  RecordProperty("peak_A", std::to_string(peak));
  EXPECT_NEAR(sil->plant().motor().state().iq_A, 10.0, 0.1);
  EXPECT_NEAR(sil->plant().motor().state().id_A, 0.0, 0.1);
}

TEST(SilCurrentMode, TorqueFollowsTheTorqueConstant) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  sil->command(current_cmd(0.0, 8.0));
  sil->run(400);
  const auto& m = rig.plant.motor;
  const double kt = 1.5 * m.pole_pairs * m.flux_linkage_Wb;  // conventions.md
  EXPECT_NEAR(sil->status().torque_Nm, kt * 8.0, kt * 0.1);
}

TEST(SilVelocityMode, NoSteadyStateErrorUnderALoadStep) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  auto cmd = position_cmd(std::numeric_limits<double>::quiet_NaN(), 5.0);
  cmd.accel_limit_rev_s2 = 100.0;
  sil->command(cmd);
  sil->run_for(0.3);
  sil->set_load_torque_Nm(0.15);  // ≈ 6 A of iq
  sil->run_for(0.4);
  double sum = 0;
  const int n = sil->periods_for(0.1);
  for (int i = 0; i < n; ++i) {
    sil->step();
    sum += sil->true_velocity_rev_s();
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 5.0, 0.005);
  EXPECT_EQ(sil->status().fault, Fault::kNone);
  EXPECT_GT(sil->status().i_q_A, 4.0);  // it is really carrying the load
}

TEST(SilPositionMode, ReachesTargetWithinVelocityAndAccelerationLimits) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  auto cmd = position_cmd(2.0, 0.0);
  cmd.velocity_limit_rev_s = 4.0;
  cmd.accel_limit_rev_s2 = 40.0;
  sil->command(cmd);
  double max_sp_v = 0, max_sp_a = 0, max_true_v = 0, prev_sp_v = 0;
  bool complete_seen = false;
  const int n = sil->periods_for(1.2);  // ideal move: 0.1 s ramps + 0.4 s cruise = 0.6 s
  for (int i = 0; i < n; ++i) {
    sil->step();
    const auto s = sil->status();
    max_sp_v = std::max(max_sp_v, std::fabs(s.control_velocity_rev_s));
    max_sp_a = std::max(max_sp_a, std::fabs(s.control_velocity_rev_s - prev_sp_v) * 40000.0);
    prev_sp_v = s.control_velocity_rev_s;
    max_true_v = std::max(max_true_v, std::fabs(sil->true_velocity_rev_s()));
    complete_seen = complete_seen || s.trajectory_complete;
  }
  EXPECT_TRUE(complete_seen);
  EXPECT_LE(max_sp_v, 4.0 * (1 + 1e-9));
  EXPECT_LE(max_sp_a, 40.0 * (1 + 1e-6));
  EXPECT_LE(max_true_v, 4.0 * 1.05);
  EXPECT_NEAR(sil->true_position_rev(), 2.0, 0.002);
}

// Frictionless rotor: what the test measures is the controller's spring and damper alone.
Rig<double> frictionless() {
  auto rig = x4114_rig<double>();
  rig.plant.motor.coulomb_Nm = 0;
  rig.plant.motor.viscous_Nms_rad = 0;
  return rig;
}

TEST(SilImpedance, StiffnessIsKpTimesKpScale) {
  auto rig = frictionless();
  auto sil = make(rig);
  sil->run(40);
  const double p0 = sil->true_position_rev();
  auto cmd = position_cmd(p0, 0.0);
  cmd.kp_scale = 0.5;
  cmd.kd_scale = 1.0;
  sil->command(cmd);
  sil->run_for(0.1);
  const double tau = 0.1;
  sil->set_load_torque_Nm(tau);  // pushes toward negative positions
  sil->run_for(0.5);
  const double deflection = p0 - sil->true_position_rev();
  const double k = tau / deflection;
  EXPECT_NEAR(k / (rig.servo.pid_position_kp_Nm_rev * 0.5), 1.0, 0.05) << "k = " << k;
}

TEST(SilImpedance, DampingIsKdTimesKdScale) {
  auto rig = frictionless();
  auto sil = make(rig);
  auto cmd = position_cmd(0.0, 0.0);
  cmd.kp_scale = 0.0;
  cmd.kd_scale = 0.5;
  sil->command(cmd);
  sil->run(40);
  const double tau = 0.05;
  sil->set_load_torque_Nm(-tau);  // drives the rotor forward against the damper
  sil->run_for(0.3);
  double sum = 0;
  const int n = sil->periods_for(0.1);
  for (int i = 0; i < n; ++i) {
    sil->step();
    sum += sil->true_velocity_rev_s();
  }
  const double b = tau / (sum / n);
  EXPECT_NEAR(b / (rig.servo.pid_position_kd_Nm_s_rev * 0.5), 1.0, 0.05) << "b = " << b;
}

TEST(SilImpedance, MaximumTorqueIsNeverExceeded) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  auto cmd = position_cmd(3.0, 0.0);  // far away, stiff: the law saturates
  cmd.kp_scale = 5.0;
  cmd.max_torque_Nm = 0.12;
  sil->command(cmd);
  const auto& m = rig.plant.motor;
  const double kt = 1.5 * m.pole_pairs * m.flux_linkage_Wb;
  double max_cmd = 0, max_true = 0;
  for (int i = 0; i < int(sil->periods_for(0.5)); ++i) {
    sil->step();
    max_cmd = std::max(max_cmd, std::fabs(sil->status().torque_cmd_Nm));
    max_true = std::max(max_true, std::fabs(kt * sil->plant().motor().state().iq_A));
  }
  EXPECT_LE(max_cmd, 0.12);
  EXPECT_GT(max_cmd, 0.119);  // it was really limiting
  EXPECT_LE(max_true, 0.12 * 1.05);
}

double top_speed_rev_s(bool field_weakening) {
  auto rig = x4114_rig<double>();
  rig.servo.field_weakening_enable = field_weakening;
  rig.servo.field_weakening_max_id_A = 15.0;
  rig.servo.max_current_A = 20.0;
  rig.servo.peak_current_A = 20.0;
  rig.servo.max_velocity_rev_s = 1000.0;
  rig.servo.encoder_max_speed_rev_s = 400.0;
  auto sil = make(rig);
  auto cmd = position_cmd(std::numeric_limits<double>::quiet_NaN(), 400.0);  // beyond reach
  cmd.accel_limit_rev_s2 = 1000.0;
  cmd.kp_scale = 0.0;  // pure velocity loop: the unreachable setpoint must not wind up a position error
  sil->command(cmd);
  double max_i = 0;
  sil->run_for(0.6);
  double sum = 0;
  const int n = sil->periods_for(0.1);
  for (int i = 0; i < n; ++i) {
    sil->step();
    sum += sil->true_velocity_rev_s();
    const auto& st = sil->plant().motor().state();
    max_i = std::max(max_i, std::hypot(st.id_A, st.iq_A));
  }
  EXPECT_EQ(sil->status().fault, Fault::kNone);
  EXPECT_LE(max_i, 20.0 * 1.05) << "current outside the limit circle";
  return sum / n;
}

TEST(SilFieldWeakening, RaisesNoLoadTopSpeedByAtLeastThirtyPercent) {
  const double base = top_speed_rev_s(false);
  const double weakened = top_speed_rev_s(true);
  // Without weakening the speed is bounded by the back-EMF reaching the voltage limit.
  const auto m = motor::x4114_class<double>();
  const double vmax = 0.97 * 24.0 / std::sqrt(3.0);
  EXPECT_LT(base, vmax / m.flux_linkage_Wb / m.pole_pairs / (2 * kPi) * 1.01);
  EXPECT_GE(weakened / base, 1.3) << base << " -> " << weakened << " rev/s";
  RecordProperty("top_speed_rev_s", std::to_string(base) + " -> " + std::to_string(weakened));
}

}  // namespace
}  // namespace focrt::fw::test
