// Mode, fault and limit numbers of the servo, numbered as moteus numbers them (REFERENCE-FACTS.md), so the
// CAN register server can put them on the wire unchanged. The mode enum is the protocol's
// (focrt/protocol/mode.hpp), shared with the host; the servo implements stopped, fault, voltage dq, current,
// position, position timeout, zero velocity and brake, and ignores a command for any other mode. Only the
// fault and limit values focrt implements are listed; a value must never be renumbered.
#pragma once

#include <cstdint>

#include "focrt/protocol/mode.hpp"

namespace focrt::fw {

using Mode = protocol::Mode;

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
