// Every fault injected in SIL ends with the gates off (freewheel) — overcurrent in the same
// ISR that sampled it, the others within 1 ms (40 periods at 40 kHz) — with moteus' fault code, latched until
// a stop. Brake only when commanded; nothing drives current after a fault.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "sim_helpers.hpp"

namespace focrt::fw::test {
namespace {

constexpr int kOneMsPeriods = 40;

struct FaultRun {
  int periods_to_gates_off = -1;  // periods after the injection until the bridge was off
  Fault fault = Fault::kNone;
  Mode mode = Mode::kStopped;
  bool brake_seen = false;
};

// Runs a driven motor (current mode, 5 A, spinning), injects, and steps until the gates are off.
FaultRun inject_and_watch(sil::SilController<double>& sil, const std::function<void()>& inject,
                          int max_periods) {
  FaultRun r;
  inject();
  for (int n = 0; n < max_periods; ++n) {
    sil.step();
    r.brake_seen = r.brake_seen || sil.hal().applied_gates() == Gates::kBrake;
    if (sil.hal().applied_gates() == Gates::kOff) {
      r.periods_to_gates_off = n + 1;
      break;
    }
  }
  const auto s = sil.status();
  r.fault = s.fault;
  r.mode = s.mode;
  return r;
}

std::unique_ptr<sil::SilController<double>> running_motor() {
  auto sil = make(x4114_rig<double>());
  sil->command(current_cmd(0.0, 3.0));
  sil->run_for(0.05);
  EXPECT_EQ(sil->hal().applied_gates(), Gates::kOn);
  EXPECT_EQ(sil->status().mode, Mode::kCurrent);
  return sil;
}

// After a fault: stays latched and off whatever is commanded, until a stop.
void expect_latched_until_stop(sil::SilController<double>& sil, Fault expected) {
  sil.command(current_cmd(0.0, 5.0));
  for (int n = 0; n < 400; ++n) {
    sil.step();
    ASSERT_EQ(sil.hal().applied_gates(), Gates::kOff) << "gates re-enabled while latched";
  }
  EXPECT_EQ(sil.status().fault, expected);
  EXPECT_EQ(sil.status().mode, Mode::kFault);
  sil.command(stop_cmd<double>());
  sil.step();
  EXPECT_EQ(sil.status().mode, Mode::kStopped);
  EXPECT_EQ(sil.status().fault, Fault::kNone);
}

TEST(SilFaults, PhaseShortTripsOvercurrentInTheSameIsr) {
  auto sil = running_motor();
  const double trip = 1.25 * sil->servo().config().peak_current_A;
  sil->plant().inject_phase_short(0, 1, 0.02);
  int sampled_over = -1;
  for (int n = 0; n < 200 && sampled_over < 0; ++n) {
    sil->step();
    const auto& a = sil->hal().last_adc();
    const double peak = std::max({std::fabs(a.i_a_A), std::fabs(a.i_b_A), std::fabs(a.i_c_A)});
    if (peak > trip) {
      sampled_over = n;
      // The ISR that saw it has already switched the bridge off: the period it governs runs gates-off.
      EXPECT_EQ(sil->hal().applied_gates(), Gates::kOff);
      EXPECT_EQ(sil->status().fault, Fault::kMotorDriver);
      EXPECT_EQ(sil->status().fault_isr_count, sil->status().isr_count);
    } else {
      ASSERT_EQ(sil->status().fault, Fault::kNone) << "tripped below the threshold";
    }
  }
  ASSERT_GE(sampled_over, 0) << "short never produced an overcurrent sample";
  sil->plant().clear_phase_short();
  expect_latched_until_stop(*sil, Fault::kMotorDriver);
}

TEST(SilFaults, CurrentSensorFaultTripsOvercurrentInTheSameIsr) {
  auto sil = running_motor();
  sil->plant().set_current_measurement_fault({1, 1, 1}, {70.0, 0.0, 0.0});  // amplifier offset, +70 A
  sil->step();
  EXPECT_EQ(sil->hal().applied_gates(), Gates::kOff);
  EXPECT_EQ(sil->status().fault, Fault::kMotorDriver);
  sil->plant().clear_current_measurement_fault();
  expect_latched_until_stop(*sil, Fault::kMotorDriver);
}

struct Case {
  const char* name;
  Fault expected;
  std::function<void(sil::SilController<double>&)> inject;
  std::function<void(sil::SilController<double>&)> clear;
};

class SilSlowFaults : public ::testing::TestWithParam<int> {};

const Case kCases[] = {
    {"over-temperature", Fault::kOverTemperature, [](auto& s) { s.plant().set_winding_temp_C(80.0); },
     [](auto& s) { s.plant().set_winding_temp_C(25.0); }},
    {"under-voltage", Fault::kUnderVoltage, [](auto& s) { s.set_vbus_V(6.0); },
     [](auto& s) { s.set_vbus_V(24.0); }},
    {"over-voltage", Fault::kOverVoltage, [](auto& s) { s.set_vbus_V(50.0); },
     [](auto& s) { s.set_vbus_V(24.0); }},
    {"encoder loss", Fault::kEncoder, [](auto& s) { s.plant().encoder().lose_signal(true); },
     [](auto& s) { s.plant().encoder().lose_signal(false); }},
    {"encoder jump", Fault::kEncoder, [](auto& s) { s.plant().encoder().jump(1500); }, [](auto&) {}},
    {"isr overrun", Fault::kPwmCycleOverrun, [](auto& s) { s.hal().inject_isr_cycles(5000); }, [](auto&) {}},
    {"timing violation", Fault::kTimingViolation, [](auto& s) { s.hal().inject_period_jitter(1000); },
     [](auto&) {}},
};

TEST_P(SilSlowFaults, GatesOffWithinOneMillisecondWithTheFaultCodeAndLatched) {
  const Case& c = kCases[GetParam()];
  SCOPED_TRACE(c.name);
  auto sil = running_motor();
  FaultRun r = inject_and_watch(
      *sil, [&] { c.inject(*sil); }, 2000);
  ASSERT_GT(r.periods_to_gates_off, 0) << "gates never went off";
  EXPECT_LE(r.periods_to_gates_off, kOneMsPeriods);
  EXPECT_EQ(r.fault, c.expected);
  EXPECT_EQ(r.mode, Mode::kFault);
  EXPECT_FALSE(r.brake_seen);
  c.clear(*sil);
  expect_latched_until_stop(*sil, c.expected);
}

INSTANTIATE_TEST_SUITE_P(AllSlowFaults, SilSlowFaults, ::testing::Range(0, int(std::size(kCases))));

TEST(SilFaults, NothingDrivesCurrentAfterAFault) {
  auto sil = running_motor();
  sil->plant().encoder().lose_signal(true);
  sil->run(5);
  ASSERT_EQ(sil->status().fault, Fault::kEncoder);
  sil->plant().encoder().lose_signal(false);
  for (int n = 0; n < 4000; ++n) {  // 0.1 s, with commands arriving
    if (n % 40 == 0) sil->command(current_cmd(0.0, 10.0));
    sil->step();
    ASSERT_EQ(sil->hal().applied_gates(), Gates::kOff);
    ASSERT_EQ(sil->status().i_q_ref_A, 0.0);
  }
  const auto& st = sil->plant().motor().state();
  EXPECT_LT(std::hypot(st.id_A, st.iq_A), 0.05) << "current still flowing in the freewheeling motor";
}

TEST(SilFaults, OverTemperatureDeratesLinearlyBeforeFaulting) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  sil->plant().motor().lock_speed(0.0);
  sil->plant().set_winding_temp_C(62.5);  // half-way between derate (50) and fault (75)
  sil->command(current_cmd(0.0, 40.0));
  sil->run(400);
  const auto s = sil->status();
  EXPECT_EQ(s.fault, Fault::kNone);
  EXPECT_NEAR(s.current_limit_A, 0.5 * rig.servo.peak_current_A, 1.0);
  EXPECT_NEAR(s.i_q_A, 0.5 * rig.servo.peak_current_A, 1.0);
  EXPECT_EQ(s.limit, Limit::kCurrent);
}

ServoCommand<double> watched_current(double timeout_s) {
  auto c = current_cmd(0.0, 3.0);
  c.watchdog_timeout_s = timeout_s;
  return c;
}

TEST(SilWatchdog, MissingCurrentCommandsTurnTheGatesOffWithinOneMillisecondOfTheTimeout) {
  auto rig = x4114_rig<double>();  // defaults: servo.timeout_mode = 12, which damps only position modes
  auto sil = make(rig);
  sil->command(watched_current(-1.0));  // servo.default_timeout_s = 0.1 s
  const int timeout_periods = int(0.1 * 40000);
  int off_at = -1;
  for (int n = 0; n < timeout_periods + 200; ++n) {
    sil->step();
    if (n > 10 && sil->hal().applied_gates() == Gates::kOff) {
      off_at = n + 1;
      break;
    }
  }
  ASSERT_GT(off_at, 0);
  EXPECT_GE(off_at, timeout_periods);
  EXPECT_LE(off_at, timeout_periods + kOneMsPeriods);
  EXPECT_EQ(sil->status().mode, Mode::kPositionTimeout);
  // Latched: commands do not revive it, a stop does.
  sil->command(watched_current(-1.0));
  sil->run(100);
  EXPECT_EQ(sil->status().mode, Mode::kPositionTimeout);
  EXPECT_EQ(sil->hal().applied_gates(), Gates::kOff);
  sil->command(stop_cmd<double>());
  sil->step();
  EXPECT_EQ(sil->status().mode, Mode::kStopped);
}

TEST(SilWatchdog, PositionModeTimeoutDampsMotion) {
  auto rig = x4114_rig<double>();  // servo.timeout_mode = 12: damping, as moteus
  auto sil = make(rig);
  auto cmd = position_cmd(std::numeric_limits<double>::quiet_NaN(), 10.0);
  cmd.accel_limit_rev_s2 = 200.0;
  cmd.watchdog_timeout_s = 0.2;
  sil->command(cmd);
  sil->run_for(0.19);
  const double v_before = sil->true_velocity_rev_s();
  ASSERT_NEAR(v_before, 10.0, 0.5);
  sil->run_for(0.02);
  EXPECT_EQ(sil->status().mode, Mode::kPositionTimeout);
  sil->run_for(0.3);
  EXPECT_LT(std::fabs(sil->true_velocity_rev_s()), 0.2);  // the damper stopped it
  EXPECT_EQ(sil->hal().applied_gates(), Gates::kOn);      // damping, not freewheel
}

TEST(SilWatchdog, PositionModeTimeoutFreewheelsWhenConfiguredTo) {
  auto rig = x4114_rig<double>();
  rig.servo.timeout_mode = 0;
  auto sil = make(rig);
  auto cmd = position_cmd(0.2, 0.0);
  cmd.watchdog_timeout_s = 0.05;
  sil->command(cmd);
  const int timeout_periods = int(0.05 * 40000);
  sil->run(uint32_t(timeout_periods - 5));
  ASSERT_EQ(sil->hal().applied_gates(), Gates::kOn);
  int off_at = -1;
  for (int n = timeout_periods - 5; n < timeout_periods + 100 && off_at < 0; ++n) {
    sil->step();
    if (sil->hal().applied_gates() == Gates::kOff) off_at = n + 1;
  }
  ASSERT_GT(off_at, 0);
  EXPECT_LE(off_at, timeout_periods + kOneMsPeriods);
  EXPECT_EQ(sil->status().mode, Mode::kPositionTimeout);
}

TEST(SilWatchdog, CommandsArrivingInTimeKeepTheModeRunning) {
  auto sil = make(x4114_rig<double>());
  for (int n = 0; n < 20000; ++n) {
    if (n % 400 == 0) sil->command(watched_current(0.05));  // every 10 ms, timeout 50 ms
    sil->step();
  }
  EXPECT_EQ(sil->status().mode, Mode::kCurrent);
}

TEST(SilBrake, BrakeOnlyWhenCommanded) {
  auto sil = make(x4114_rig<double>());
  auto vel = position_cmd(std::numeric_limits<double>::quiet_NaN(), 20.0);
  vel.accel_limit_rev_s2 = 500.0;
  const ServoCommand<double> sequence[] = {current_cmd(0.0, 4.0), vel, stop_cmd<double>(), vel};
  for (const auto& c : sequence) {
    sil->command(c);
    for (int n = 0; n < 4000; ++n) {
      sil->step();
      ASSERT_NE(sil->hal().applied_gates(), Gates::kBrake);
    }
  }
  // A fault while spinning freewheels, it does not brake.
  sil->plant().encoder().lose_signal(true);
  for (int n = 0; n < 400; ++n) {
    sil->step();
    ASSERT_NE(sil->hal().applied_gates(), Gates::kBrake);
  }
  sil->plant().encoder().lose_signal(false);
  sil->command(stop_cmd<double>());
  sil->step();
  const double v_spin = sil->true_velocity_rev_s();
  ServoCommand<double> brake;
  brake.mode = Mode::kBrake;
  sil->command(brake);
  sil->run(2);
  EXPECT_EQ(sil->hal().applied_gates(), Gates::kBrake);
  EXPECT_EQ(sil->status().mode, Mode::kBrake);
  sil->run_for(0.2);
  EXPECT_LT(std::fabs(sil->true_velocity_rev_s()), std::fabs(v_spin));  // the short slows it
}

}  // namespace
}  // namespace focrt::fw::test
