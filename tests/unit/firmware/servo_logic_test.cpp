// The servo's mode and fault logic against a scripted hardware layer (moteus' test-context pattern: the
// HAL records every call and returns what the test scripts), one ISR step at a time.
#include "focrt/fw/servo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace focrt::fw {
namespace {

struct ScriptedHal {
  // Scripted inputs.
  AdcSample<float> adc{0.0f, 0.0f, 0.0f, 24.0f, 30.0f};
  EncoderSample enc{1000, true};
  IsrTiming timing{100, 4250, 4250, false};
  // Recorded outputs, per ISR step.
  std::vector<Gates> gate_calls;
  int duty_calls = 0;
  PhaseDuties<float> last_duty{};
  float rate = 0;

  void set_pwm_rate_Hz(float r) { rate = r; }
  std::uint32_t encoder_counts_per_rev() const { return 16384; }
  AdcSample<float> isr_read_adc() { return adc; }
  EncoderSample isr_read_encoder() { return enc; }
  IsrTiming isr_timing() { return timing; }
  void isr_set_duties(const PhaseDuties<float>& d) {
    ++duty_calls;
    last_duty = d;
  }
  void isr_set_gates(Gates g) { gate_calls.push_back(g); }
  Gates last_gates() const { return gate_calls.empty() ? Gates::kOff : gate_calls.back(); }
};
static_assert(Hal<ScriptedHal, float>);

ServoCommand<float> current(float iq) {
  ServoCommand<float> c;
  c.mode = Mode::kCurrent;
  c.i_q_A = iq;
  c.watchdog_timeout_s = std::numeric_limits<float>::quiet_NaN();
  return c;
}

TEST(ServoLogic, ModeAndFaultNumbersAreMoteus) {
  EXPECT_EQ(int(Mode::kStopped), 0);
  EXPECT_EQ(int(Mode::kFault), 1);
  EXPECT_EQ(int(Mode::kVoltageDq), 8);
  EXPECT_EQ(int(Mode::kCurrent), 9);
  EXPECT_EQ(int(Mode::kPosition), 10);
  EXPECT_EQ(int(Mode::kPositionTimeout), 11);
  EXPECT_EQ(int(Mode::kZeroVelocity), 12);
  EXPECT_EQ(int(Mode::kBrake), 15);
  EXPECT_EQ(int(Fault::kMotorDriver), 33);
  EXPECT_EQ(int(Fault::kOverVoltage), 34);
  EXPECT_EQ(int(Fault::kEncoder), 35);
  EXPECT_EQ(int(Fault::kMotorNotConfigured), 36);
  EXPECT_EQ(int(Fault::kPwmCycleOverrun), 37);
  EXPECT_EQ(int(Fault::kOverTemperature), 38);
  EXPECT_EQ(int(Fault::kUnderVoltage), 40);
  EXPECT_EQ(int(Fault::kConfigChanged), 41);
  EXPECT_EQ(int(Fault::kTimingViolation), 46);
}

TEST(ServoLogic, StoppedNeverEnablesTheGates) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  for (int i = 0; i < 100; ++i) servo.isr_step();
  for (Gates g : hal.gate_calls) EXPECT_EQ(g, Gates::kOff);
  EXPECT_EQ(hal.duty_calls, 0);
  EXPECT_FLOAT_EQ(hal.rate, 40000.0f);
}

TEST(ServoLogic, CommandTakesEffectAtTheNextIsrStep) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  servo.isr_step();
  servo.command(current(2.0f));
  EXPECT_EQ(servo.status().mode, Mode::kStopped);  // not yet: the ISR swaps at its period boundary
  servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kCurrent);
  EXPECT_EQ(hal.last_gates(), Gates::kOn);
  EXPECT_FLOAT_EQ(servo.status().i_q_ref_A, 2.0f);
}

TEST(ServoLogic, OvercurrentSampleTurnsTheGatesOffInTheSameStepAndWritesNoDuty) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  servo.command(current(2.0f));
  servo.isr_step();
  ASSERT_EQ(hal.last_gates(), Gates::kOn);
  const int duties_before = hal.duty_calls;
  hal.adc.i_b_A = 1.26f * servo.config().peak_current_A;  // above the 1.25× trip
  servo.isr_step();
  EXPECT_EQ(hal.last_gates(), Gates::kOff);
  EXPECT_EQ(hal.duty_calls, duties_before);
  EXPECT_EQ(servo.status().fault, Fault::kMotorDriver);
  EXPECT_EQ(servo.status().mode, Mode::kFault);
}

TEST(ServoLogic, CurrentJustBelowTheTripDoesNotFault) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  servo.command(current(2.0f));
  hal.adc.i_a_A = 1.24f * servo.config().peak_current_A;
  for (int i = 0; i < 10; ++i) servo.isr_step();
  EXPECT_EQ(servo.status().fault, Fault::kNone);
}

TEST(ServoLogic, NanCurrentSampleTrips) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  servo.command(current(2.0f));
  servo.isr_step();
  hal.adc.i_c_A = std::numeric_limits<float>::quiet_NaN();
  servo.isr_step();
  EXPECT_EQ(servo.status().fault, Fault::kMotorDriver);
  EXPECT_EQ(hal.last_gates(), Gates::kOff);
}

TEST(ServoLogic, FaultIsLatchedUntilAStopCommand) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  servo.command(current(2.0f));
  hal.adc.vbus_V = 5.0f;
  servo.isr_step();
  ASSERT_EQ(servo.status().fault, Fault::kUnderVoltage);
  hal.adc.vbus_V = 24.0f;
  servo.command(current(2.0f));
  for (int i = 0; i < 10; ++i) servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kFault);
  EXPECT_EQ(hal.last_gates(), Gates::kOff);
  servo.command(ServoCommand<float>{});
  servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kStopped);
  EXPECT_EQ(servo.status().fault, Fault::kNone);
  servo.command(current(2.0f));
  servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kCurrent);
}

TEST(ServoLogic, FaultsAreCheckedOnlyWhileTheBridgeMayBeOn) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  hal.adc.vbus_V = 5.0f;  // a sagging bus while stopped is not a fault
  for (int i = 0; i < 10; ++i) servo.isr_step();
  EXPECT_EQ(servo.status().fault, Fault::kNone);
  servo.command(current(1.0f));
  servo.isr_step();
  EXPECT_EQ(servo.status().fault, Fault::kUnderVoltage);
}

TEST(ServoLogic, TimingFaultsComeFromTheHalTiming) {
  {
    ScriptedHal hal;
    Servo<ScriptedHal> servo(hal);
    servo.command(current(1.0f));
    hal.timing.overrun = true;
    servo.isr_step();
    EXPECT_EQ(servo.status().fault, Fault::kPwmCycleOverrun);
  }
  {
    ScriptedHal hal;
    Servo<ScriptedHal> servo(hal);
    servo.command(current(1.0f));
    hal.timing.cycles_since_last = 4250 * 2;  // a missed update event
    servo.isr_step();
    EXPECT_EQ(servo.status().fault, Fault::kTimingViolation);
  }
}

TEST(ServoLogic, ConfSetOfTheCurrentGainChangesTheRunningLoop) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  ASSERT_EQ(servo.set_config_value("servo.pid_dq.kp", 0.1f), ConfigSetResult::kOk);
  ASSERT_EQ(servo.set_config_value("servo.pid_dq.ki", 0.0f), ConfigSetResult::kOk);
  servo.command(current(1.0f));
  servo.isr_step();
  const float vq1 = servo.status().v_q_V;  // kp·e with e = 1 A (rotor at rest: no feed-forward)
  EXPECT_NEAR(vq1, 0.1f, 1e-5f);
  ASSERT_EQ(servo.set_config_value("servo.pid_dq.kp", 0.3f), ConfigSetResult::kOk);
  servo.isr_step();
  EXPECT_NEAR(servo.status().v_q_V, 0.3f, 1e-5f);
  EXPECT_EQ(servo.status().mode, Mode::kCurrent);  // no bump to stopped
}

TEST(ServoLogic, InvalidConfigurationIsRefusedAndTheOldOneStays) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  EXPECT_EQ(servo.set_config_value("servo.fault_temperature", 20.0f), ConfigSetResult::kOutOfRange);
  EXPECT_FLOAT_EQ(servo.config().fault_temperature_C, 75.0f);
}

TEST(ServoLogic, BrakeIsAppliedOnlyInBrakeMode) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  servo.command(current(1.0f));
  for (int i = 0; i < 5; ++i) servo.isr_step();
  for (Gates g : hal.gate_calls) EXPECT_NE(g, Gates::kBrake);
  ServoCommand<float> b;
  b.mode = Mode::kBrake;
  servo.command(b);
  servo.isr_step();
  EXPECT_EQ(hal.last_gates(), Gates::kBrake);
}

TEST(ServoLogic, CurrentCommandIsClampedToTheLimitCircle) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  auto c = current(100.0f);
  c.i_d_A = -100.0f;
  servo.command(c);
  servo.isr_step();
  const auto s = servo.status();
  EXPECT_LE(std::hypot(s.i_d_ref_A, s.i_q_ref_A), servo.config().peak_current_A * 1.0001f);
  EXPECT_EQ(s.limit, Limit::kCurrent);
}

TEST(ServoLogic, WatchdogExpiryEntersPositionTimeoutAfterTheConfiguredPeriods) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  auto c = current(1.0f);
  c.watchdog_timeout_s = 0.001f;  // 40 periods at 40 kHz
  servo.command(c);
  for (int i = 0; i < 41; ++i) servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kCurrent);
  servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kPositionTimeout);
}

ServoCommand<float> of_mode(Mode m) {
  ServoCommand<float> c;
  c.mode = m;
  c.watchdog_timeout_s = std::numeric_limits<float>::quiet_NaN();
  return c;
}

// motor.poles 0 is "not configured" (moteus' uncalibrated default): the configuration is accepted, but
// every driving mode faults 36 with the gates off and no duty written; a stop clears it, brake still works.
TEST(ServoLogic, DrivingModesFaultWhileTheMotorIsNotConfigured) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  ASSERT_EQ(servo.set_config_value("motor.poles", 0.0f), ConfigSetResult::kOk);
  for (Mode m : {Mode::kVoltageDq, Mode::kCurrent, Mode::kPosition, Mode::kZeroVelocity}) {
    servo.command(of_mode(m));
    for (int i = 0; i < 5; ++i) servo.isr_step();
    EXPECT_EQ(servo.status().mode, Mode::kFault) << int(m);
    EXPECT_EQ(servo.status().fault, Fault::kMotorNotConfigured) << int(m);
    servo.command(of_mode(Mode::kStopped));
    servo.isr_step();
    EXPECT_EQ(servo.status().fault, Fault::kNone);
  }
  for (Gates g : hal.gate_calls) EXPECT_EQ(g, Gates::kOff);
  EXPECT_EQ(hal.duty_calls, 0);
  servo.command(of_mode(Mode::kBrake));
  servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kBrake);
  EXPECT_EQ(hal.last_gates(), Gates::kBrake);
  // Configured again: the same command drives.
  servo.command(of_mode(Mode::kStopped));
  servo.isr_step();
  ASSERT_EQ(servo.set_config_value("motor.poles", 14.0f), ConfigSetResult::kOk);
  servo.command(current(1.0f));
  servo.isr_step();
  EXPECT_EQ(servo.status().mode, Mode::kCurrent);
  EXPECT_EQ(hal.last_gates(), Gates::kOn);
}

// Motor constants the firmware cannot run are never accepted (the schema's ranges), so the servo never
// holds a configuration with them.
TEST(ServoLogic, UnusableMotorConstantsAreRefused) {
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  for (const char* key : {"motor.resistance_ohm", "motor.inductance_H", "motor.Kv", "encoder.cpr"}) {
    EXPECT_EQ(servo.set_config_value(key, 0.0f), ConfigSetResult::kOutOfRange) << key;
    EXPECT_EQ(servo.set_config_value(key, -1.0f), ConfigSetResult::kOutOfRange) << key;
    EXPECT_EQ(servo.set_config_value(key, std::numeric_limits<float>::infinity()),
              ConfigSetResult::kOutOfRange)
        << key;
    EXPECT_EQ(servo.set_config_value(key, std::numeric_limits<float>::quiet_NaN()),
              ConfigSetResult::kOutOfRange)
        << key;
  }
}

// A new pole count, phase order or encoder offset/resolution while driving would make the electrical angle
// jump: fault 41 with the gates off, as moteus faults when its position configuration changes under it.
// A gain change is not such a change (ConfSetOfTheCurrentGainChangesTheRunningLoop).
TEST(ServoLogic, MotorGeometryChangedWhileDrivingFaults) {
  const struct {
    const char* key;
    float value;
    Fault expected;
  } cases[] = {{"motor.poles", 14.0f, Fault::kConfigChanged},
               {"motor.invert", 1.0f, Fault::kConfigChanged},
               {"encoder.offset_rev", 0.25f, Fault::kConfigChanged},
               {"encoder.cpr", 4096.0f, Fault::kConfigChanged},
               {"motor.poles", 0.0f, Fault::kMotorNotConfigured}};
  for (const auto& c : cases) {
    ScriptedHal hal;
    Servo<ScriptedHal> servo(hal);
    servo.command(current(1.0f));
    servo.isr_step();
    ASSERT_EQ(servo.status().mode, Mode::kCurrent) << c.key;
    ASSERT_EQ(servo.set_config_value(c.key, c.value), ConfigSetResult::kOk) << c.key;
    servo.isr_step();
    EXPECT_EQ(servo.status().mode, Mode::kFault) << c.key;
    EXPECT_EQ(servo.status().fault, c.expected) << c.key;
    EXPECT_EQ(hal.last_gates(), Gates::kOff) << c.key;
  }
  // The same change while stopped is no fault.
  ScriptedHal hal;
  Servo<ScriptedHal> servo(hal);
  servo.isr_step();
  ASSERT_EQ(servo.set_config_value("motor.poles", 14.0f), ConfigSetResult::kOk);
  servo.isr_step();
  EXPECT_EQ(servo.status().fault, Fault::kNone);
}

}  // namespace
}  // namespace focrt::fw
