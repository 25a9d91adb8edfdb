// The moteus mode numbers (register 0x000), the one mode enum of focrt: the firmware's servo state
// (fw::Mode), the host protocol's command builders and reply parser (protocol::Mode) and the shared-memory
// messages (interfaces::MotorMode) all use this type. The numbers are moteus' own, so a mode goes on the
// wire unchanged; a value must never be renumbered. Which modes a side implements is that side's business
// (the firmware accepts a subset as commands, see fw/modes.hpp and the register handler).
#pragma once

#include <cstdint>
#include <type_traits>

namespace focrt::protocol {

enum class Mode : std::uint8_t {
  kStopped = 0,  // gates off (freewheel); the only write that clears a latched fault
  kFault = 1,    // latched, gates off, until a stop command
  kEnabling = 2,
  kCalibrating = 3,
  kCalibrationComplete = 4,
  kPwm = 5,
  kVoltage = 6,
  kVoltageFoc = 7,
  kVoltageDq = 8,
  kCurrent = 9,
  kPosition = 10,  // also velocity mode (NaN position) and impedance (kp/kd scales, ff torque)
  kPositionTimeout = 11,
  kZeroVelocity = 12,
  kStayWithin = 13,
  kMeasureInductance = 14,
  kBrake = 15,  // active short, only when commanded
};

// One byte, as register 0x000 is read and written as int8 and as the shared-memory messages lay it out.
static_assert(std::is_same_v<std::underlying_type_t<Mode>, std::uint8_t> && sizeof(Mode) == 1);

// The numbers moteus documents for register 0x000 (docs/protocol/registers.md, "0x000 - Mode"):
// 0 stopped, 1 fault, 2-4 preparing to operate, 5 PWM, 6 voltage, 7 voltage FOC, 8 voltage DQ, 9 current,
// 10 position, 11 timeout, 12 zero velocity, 13 stay within, 14 measure inductance, 15 brake.
static_assert(static_cast<int>(Mode::kStopped) == 0);
static_assert(static_cast<int>(Mode::kFault) == 1);
static_assert(static_cast<int>(Mode::kEnabling) == 2);
static_assert(static_cast<int>(Mode::kCalibrating) == 3);
static_assert(static_cast<int>(Mode::kCalibrationComplete) == 4);
static_assert(static_cast<int>(Mode::kPwm) == 5);
static_assert(static_cast<int>(Mode::kVoltage) == 6);
static_assert(static_cast<int>(Mode::kVoltageFoc) == 7);
static_assert(static_cast<int>(Mode::kVoltageDq) == 8);
static_assert(static_cast<int>(Mode::kCurrent) == 9);
static_assert(static_cast<int>(Mode::kPosition) == 10);
static_assert(static_cast<int>(Mode::kPositionTimeout) == 11);
static_assert(static_cast<int>(Mode::kZeroVelocity) == 12);
static_assert(static_cast<int>(Mode::kStayWithin) == 13);
static_assert(static_cast<int>(Mode::kMeasureInductance) == 14);
static_assert(static_cast<int>(Mode::kBrake) == 15);

// The mode's name as focrt echo prints it (moteus' names, shortened); "?" for a number that is no mode.
[[nodiscard]] constexpr const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kStopped:
      return "stopped";
    case Mode::kFault:
      return "fault";
    case Mode::kEnabling:
      return "enabling";
    case Mode::kCalibrating:
      return "calibrating";
    case Mode::kCalibrationComplete:
      return "cal-complete";
    case Mode::kPwm:
      return "pwm";
    case Mode::kVoltage:
      return "voltage";
    case Mode::kVoltageFoc:
      return "voltage-foc";
    case Mode::kVoltageDq:
      return "voltage-dq";
    case Mode::kCurrent:
      return "current";
    case Mode::kPosition:
      return "position";
    case Mode::kPositionTimeout:
      return "pos-timeout";
    case Mode::kZeroVelocity:
      return "zero-velocity";
    case Mode::kStayWithin:
      return "stay-within";
    case Mode::kMeasureInductance:
      return "measure-L";
    case Mode::kBrake:
      return "brake";
  }
  return "?";
}

}  // namespace focrt::protocol
