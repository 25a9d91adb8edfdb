// Mode and fault numbers of the servo, numbered as moteus numbers them (REFERENCE-FACTS.md), so the CAN
// register server can put them on the wire unchanged. Only the values focrt implements are listed; a value
// must never be renumbered.
#pragma once

#include <cstdint>

namespace focrt::fw {

enum class Mode : std::uint8_t {
  kStopped = 0,  // gates off (freewheel); clears a latched fault
  kFault = 1,    // latched, gates off, until a stop command
  kVoltageDq = 8,
  kCurrent = 9,
  kPosition = 10,  // also velocity mode (NaN position) and impedance (kp/kd scales, ff torque)
  kPositionTimeout = 11,
  kZeroVelocity = 12,
  kBrake = 15,  // active short, only when commanded
};

enum class Fault : std::uint8_t {
  kNone = 0,
  kMotorDriver = 33,  // overcurrent comparator model: per-sample trip above the software limit
  kOverVoltage = 34,
  kEncoder = 35,  // loss (no valid sample) or jump (a step no real motion could make)
  kMotorNotConfigured = 36,
  kPwmCycleOverrun = 37,
  kOverTemperature = 38,
  kUnderVoltage = 40,
  kConfigChanged = 41,
  kTimingViolation = 46,
};

// Non-fatal limits active while running (moteus numbers).
enum class Limit : std::uint8_t {
  kNone = 0,
  kVelocity = 96,
  kVoltage = 98,
  kCurrent = 99,
  kMotorTemperature = 101,
  kMaxTorque = 102,
  kFluxBraking = 104,
  kFieldWeakening = 105,
};

// What position-timeout mode does (servo.timeout_mode).
enum class TimeoutBehaviour : std::uint8_t { kFreewheel = 0, kDamping = 12 };

constexpr bool is_active(Mode m) {
  return m == Mode::kVoltageDq || m == Mode::kCurrent || m == Mode::kPosition ||
         m == Mode::kPositionTimeout || m == Mode::kZeroVelocity || m == Mode::kBrake;
}

}  // namespace focrt::fw
