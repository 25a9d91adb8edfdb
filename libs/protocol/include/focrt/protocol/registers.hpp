// The moteus register map (numbers, scaling class, read/write access) and the per-type integer scalings.
// encode_value/decode_value turn a physical value (SI-ish units of the register: rev, rev/s, N·m, A, V, °C,
// s, W, or a unitless scale) into a wire Value and back. Integer encodings round to the nearest LSB, map NaN
// to the most negative integer and saturate at [min+1, max]: they never wrap. Templated on the scalar so the
// MCU can scale in float and the host in double; no heap, no exceptions.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "focrt/protocol/wire.hpp"

namespace focrt::protocol {

enum class Scaling : std::uint8_t {
  kInt,  // plain integer (mode, fault, flags, versions): value = raw, no NaN, no scaling
  kPosition,
  kVelocity,
  kAcceleration,
  kTorque,
  kCurrent,
  kVoltage,
  kTemperature,
  kTime,
  kPower,
  kPwm,  // PWM and kp/kd/ilimit scales (unitless)
};

// One integer LSB as the exact rational num/den of the physical unit.
struct Lsb {
  std::uint32_t num = 1;
  std::uint32_t den = 1;
};

// LSB for an integer type; for kFloat the value is carried as is ({1, 1}).
[[nodiscard]] constexpr Lsb lsb_of(Scaling s, ValueType t) {
  if (t == ValueType::kFloat) return {1, 1};
  const auto i = static_cast<std::size_t>(t);  // 0 int8, 1 int16, 2 int32
  using Row = std::array<Lsb, 3>;
  switch (s) {
    case Scaling::kInt:
      return {1, 1};
    case Scaling::kPosition:
      return Row{{{1, 100}, {1, 10000}, {1, 100000}}}[i];
    case Scaling::kVelocity:
      return Row{{{1, 10}, {1, 4000}, {1, 100000}}}[i];
    case Scaling::kAcceleration:
      return Row{{{1, 20}, {1, 1000}, {1, 100000}}}[i];
    case Scaling::kTorque:
      return Row{{{1, 2}, {1, 100}, {1, 1000}}}[i];
    case Scaling::kCurrent:
      return Row{{{1, 1}, {1, 10}, {1, 1000}}}[i];
    case Scaling::kVoltage:
      return Row{{{1, 2}, {1, 10}, {1, 1000}}}[i];
    case Scaling::kTemperature:
      return Row{{{1, 1}, {1, 10}, {1, 1000}}}[i];
    case Scaling::kTime:
      return Row{{{1, 100}, {1, 1000}, {1, 1000000}}}[i];
    case Scaling::kPower:
      return Row{{{10, 1}, {1, 20}, {1, 10000}}}[i];
    case Scaling::kPwm:
      return Row{{{1, 127}, {1, 32767}, {1, 2147483647}}}[i];
  }
  return {1, 1};
}

[[nodiscard]] constexpr std::int32_t type_min(ValueType t) {
  switch (t) {
    case ValueType::kInt8:
      return std::numeric_limits<std::int8_t>::min();
    case ValueType::kInt16:
      return std::numeric_limits<std::int16_t>::min();
    default:
      return std::numeric_limits<std::int32_t>::min();
  }
}
[[nodiscard]] constexpr std::int32_t type_max(ValueType t) {
  switch (t) {
    case ValueType::kInt8:
      return std::numeric_limits<std::int8_t>::max();
    case ValueType::kInt16:
      return std::numeric_limits<std::int16_t>::max();
    default:
      return std::numeric_limits<std::int32_t>::max();
  }
}

// Largest magnitude a register of this scaling can carry as int32.
template <typename T>
[[nodiscard]] constexpr T max_magnitude(Scaling s) {
  const Lsb l = lsb_of(s, ValueType::kInt32);
  return T(2147483647.0) * T(l.num) / T(l.den);
}

// Largest magnitude the server accepts in a float write. For every class but pwm it is max_magnitude().
// The pwm class is also used by registers whose float form legitimately exceeds 1 (voltage-FOC theta in
// rad, a kp scale above 1), so floats there are bounded at 1000 instead of the int32 range of ±1.
template <typename T>
[[nodiscard]] constexpr T max_write_magnitude(Scaling s) {
  return s == Scaling::kPwm ? T(1000.0) : max_magnitude<T>(s);
}

template <typename T>
[[nodiscard]] inline Value encode_value(Scaling s, ValueType t, T physical) {
  static_assert(std::is_floating_point_v<T>);
  if (t == ValueType::kFloat) {
    if (s == Scaling::kInt && !std::isnan(physical)) physical = std::round(physical);
    return Value::float32(static_cast<float>(physical));
  }
  const std::int32_t lo_raw = type_min(t);
  const std::int32_t hi = type_max(t);
  std::int32_t raw = 0;
  if (s == Scaling::kInt) {
    // Plain integers have no "not set" code: NaN goes to 0 and the full range is usable.
    if (std::isnan(physical)) {
      raw = 0;
    } else if (!(physical < T(hi))) {
      raw = hi;
    } else if (!(physical > T(lo_raw))) {
      raw = lo_raw;
    } else {
      raw = static_cast<std::int32_t>(std::round(physical));
    }
  } else if (std::isnan(physical)) {
    raw = lo_raw;
  } else {
    const Lsb l = lsb_of(s, t);
    const T scaled = physical * T(l.den) / T(l.num);
    const std::int32_t lo = lo_raw + 1;  // the most negative integer is reserved for NaN
    if (!(scaled < T(hi))) {
      raw = hi;
    } else if (!(scaled > T(lo))) {
      raw = lo;
    } else {
      raw = static_cast<std::int32_t>(std::round(scaled));
    }
  }
  Value v;
  v.type = t;
  v.integer = raw;
  return v;
}

template <typename T>
[[nodiscard]] inline T decode_value(Scaling s, const Value& v) {
  static_assert(std::is_floating_point_v<T>);
  if (v.type == ValueType::kFloat) {
    const T x = static_cast<T>(v.real);
    return (s == Scaling::kInt && std::isfinite(x)) ? std::round(x) : x;
  }
  if (s == Scaling::kInt) return T(v.integer);
  if (v.integer == type_min(v.type)) return std::numeric_limits<T>::quiet_NaN();
  const Lsb l = lsb_of(s, v.type);
  // Multiply by num then divide by den: den is an exact integer, so e.g. 80/10000 is the correctly
  // rounded 0.008 rather than 80 * 0.0001.
  return T(v.integer) * T(l.num) / T(l.den);
}

enum Access : std::uint8_t { kReadable = 1, kWritable = 2, kReadWrite = 3 };

struct RegisterInfo {
  std::uint16_t number = 0;
  Scaling scaling = Scaling::kInt;
  std::uint8_t access = 0;
  const char* name = "";

  [[nodiscard]] constexpr bool readable() const { return (access & kReadable) != 0; }
  [[nodiscard]] constexpr bool writable() const { return (access & kWritable) != 0; }
};

namespace reg {
inline constexpr std::uint16_t kMode = 0x000;
inline constexpr std::uint16_t kPosition = 0x001;
inline constexpr std::uint16_t kVelocity = 0x002;
inline constexpr std::uint16_t kTorque = 0x003;
inline constexpr std::uint16_t kQCurrent = 0x004;
inline constexpr std::uint16_t kDCurrent = 0x005;
inline constexpr std::uint16_t kAbsPosition = 0x006;
inline constexpr std::uint16_t kPower = 0x007;
inline constexpr std::uint16_t kMotorTemperature = 0x00a;
inline constexpr std::uint16_t kTrajectoryComplete = 0x00b;
inline constexpr std::uint16_t kHomeState = 0x00c;
inline constexpr std::uint16_t kVoltage = 0x00d;
inline constexpr std::uint16_t kTemperature = 0x00e;
inline constexpr std::uint16_t kFault = 0x00f;
inline constexpr std::uint16_t kPwmPhaseA = 0x010;
inline constexpr std::uint16_t kPwmPhaseB = 0x011;
inline constexpr std::uint16_t kPwmPhaseC = 0x012;
inline constexpr std::uint16_t kVoltagePhaseA = 0x014;
inline constexpr std::uint16_t kVoltagePhaseB = 0x015;
inline constexpr std::uint16_t kVoltagePhaseC = 0x016;
inline constexpr std::uint16_t kVoltageFocTheta = 0x018;
inline constexpr std::uint16_t kVoltageFocVoltage = 0x019;
inline constexpr std::uint16_t kDVoltage = 0x01a;
inline constexpr std::uint16_t kQVoltage = 0x01b;
inline constexpr std::uint16_t kCommandQCurrent = 0x01c;
inline constexpr std::uint16_t kCommandDCurrent = 0x01d;
inline constexpr std::uint16_t kVoltageFocThetaRate = 0x01e;
inline constexpr std::uint16_t kCommandPosition = 0x020;
inline constexpr std::uint16_t kCommandVelocity = 0x021;
inline constexpr std::uint16_t kCommandFeedforwardTorque = 0x022;
inline constexpr std::uint16_t kCommandKpScale = 0x023;
inline constexpr std::uint16_t kCommandKdScale = 0x024;
inline constexpr std::uint16_t kCommandMaximumTorque = 0x025;
inline constexpr std::uint16_t kCommandStopPosition = 0x026;
inline constexpr std::uint16_t kCommandTimeout = 0x027;
inline constexpr std::uint16_t kCommandVelocityLimit = 0x028;
inline constexpr std::uint16_t kCommandAccelLimit = 0x029;
inline constexpr std::uint16_t kCommandFixedVoltageOverride = 0x02a;
inline constexpr std::uint16_t kCommandIlimitScale = 0x02b;
inline constexpr std::uint16_t kCommandFixedCurrentOverride = 0x02c;
inline constexpr std::uint16_t kCommandIgnorePositionBounds = 0x02d;
inline constexpr std::uint16_t kControlTorqueP = 0x030;
inline constexpr std::uint16_t kControlTorqueI = 0x031;
inline constexpr std::uint16_t kControlTorqueD = 0x032;
inline constexpr std::uint16_t kControlTorqueFeedforward = 0x033;
inline constexpr std::uint16_t kControlTorqueTotal = 0x034;
inline constexpr std::uint16_t kControlPosition = 0x038;
inline constexpr std::uint16_t kControlVelocity = 0x039;
inline constexpr std::uint16_t kControlTorque = 0x03a;
inline constexpr std::uint16_t kPositionError = 0x03b;
inline constexpr std::uint16_t kVelocityError = 0x03c;
inline constexpr std::uint16_t kTorqueError = 0x03d;
inline constexpr std::uint16_t kStayWithinLower = 0x040;
inline constexpr std::uint16_t kStayWithinUpper = 0x041;
inline constexpr std::uint16_t kStayWithinFeedforwardTorque = 0x042;
inline constexpr std::uint16_t kStayWithinKpScale = 0x043;
inline constexpr std::uint16_t kStayWithinKdScale = 0x044;
inline constexpr std::uint16_t kStayWithinMaximumTorque = 0x045;
inline constexpr std::uint16_t kStayWithinTimeout = 0x046;
inline constexpr std::uint16_t kStayWithinIlimitScale = 0x047;
inline constexpr std::uint16_t kStayWithinIgnorePositionBounds = 0x048;
inline constexpr std::uint16_t kEncoder0Position = 0x050;
inline constexpr std::uint16_t kEncoder0Velocity = 0x051;
inline constexpr std::uint16_t kEncoder1Position = 0x052;
inline constexpr std::uint16_t kEncoder1Velocity = 0x053;
inline constexpr std::uint16_t kEncoder2Position = 0x054;
inline constexpr std::uint16_t kEncoder2Velocity = 0x055;
inline constexpr std::uint16_t kEncoderValidity = 0x058;
inline constexpr std::uint16_t kModelNumber = 0x100;
inline constexpr std::uint16_t kFirmwareVersion = 0x101;
inline constexpr std::uint16_t kRegisterMapVersion = 0x102;
inline constexpr std::uint16_t kMultiplexId = 0x110;
inline constexpr std::uint16_t kSetOutputNearest = 0x130;
inline constexpr std::uint16_t kSetOutputExact = 0x131;
inline constexpr std::uint16_t kRequireReindex = 0x132;
inline constexpr std::uint16_t kRecapturePositionVelocity = 0x133;
}  // namespace reg

// Sorted by number (find_register relies on it; a unit test checks it).
inline constexpr std::array kRegisterMap{
    RegisterInfo{reg::kMode, Scaling::kInt, kReadWrite, "mode"},
    RegisterInfo{reg::kPosition, Scaling::kPosition, kReadable, "position"},
    RegisterInfo{reg::kVelocity, Scaling::kVelocity, kReadable, "velocity"},
    RegisterInfo{reg::kTorque, Scaling::kTorque, kReadable, "torque"},
    RegisterInfo{reg::kQCurrent, Scaling::kCurrent, kReadable, "q_current"},
    RegisterInfo{reg::kDCurrent, Scaling::kCurrent, kReadable, "d_current"},
    RegisterInfo{reg::kAbsPosition, Scaling::kPosition, kReadable, "abs_position"},
    RegisterInfo{reg::kPower, Scaling::kPower, kReadable, "power"},
    RegisterInfo{reg::kMotorTemperature, Scaling::kTemperature, kReadable, "motor_temperature"},
    RegisterInfo{reg::kTrajectoryComplete, Scaling::kInt, kReadable, "trajectory_complete"},
    RegisterInfo{reg::kHomeState, Scaling::kInt, kReadable, "home_state"},
    RegisterInfo{reg::kVoltage, Scaling::kVoltage, kReadable, "voltage"},
    RegisterInfo{reg::kTemperature, Scaling::kTemperature, kReadable, "temperature"},
    RegisterInfo{reg::kFault, Scaling::kInt, kReadable, "fault"},
    RegisterInfo{reg::kPwmPhaseA, Scaling::kPwm, kReadWrite, "pwm_phase_a"},
    RegisterInfo{reg::kPwmPhaseB, Scaling::kPwm, kReadWrite, "pwm_phase_b"},
    RegisterInfo{reg::kPwmPhaseC, Scaling::kPwm, kReadWrite, "pwm_phase_c"},
    RegisterInfo{reg::kVoltagePhaseA, Scaling::kVoltage, kReadWrite, "voltage_phase_a"},
    RegisterInfo{reg::kVoltagePhaseB, Scaling::kVoltage, kReadWrite, "voltage_phase_b"},
    RegisterInfo{reg::kVoltagePhaseC, Scaling::kVoltage, kReadWrite, "voltage_phase_c"},
    RegisterInfo{reg::kVoltageFocTheta, Scaling::kPwm, kReadWrite, "voltage_foc_theta"},
    RegisterInfo{reg::kVoltageFocVoltage, Scaling::kVoltage, kReadWrite, "voltage_foc_voltage"},
    RegisterInfo{reg::kDVoltage, Scaling::kVoltage, kReadWrite, "d_voltage"},
    RegisterInfo{reg::kQVoltage, Scaling::kVoltage, kReadWrite, "q_voltage"},
    RegisterInfo{reg::kCommandQCurrent, Scaling::kCurrent, kReadWrite, "command_q_current"},
    RegisterInfo{reg::kCommandDCurrent, Scaling::kCurrent, kReadWrite, "command_d_current"},
    RegisterInfo{reg::kVoltageFocThetaRate, Scaling::kVelocity, kReadWrite, "voltage_foc_theta_rate"},
    RegisterInfo{reg::kCommandPosition, Scaling::kPosition, kReadWrite, "command_position"},
    RegisterInfo{reg::kCommandVelocity, Scaling::kVelocity, kReadWrite, "command_velocity"},
    RegisterInfo{reg::kCommandFeedforwardTorque, Scaling::kTorque, kReadWrite, "command_feedforward_torque"},
    RegisterInfo{reg::kCommandKpScale, Scaling::kPwm, kReadWrite, "command_kp_scale"},
    RegisterInfo{reg::kCommandKdScale, Scaling::kPwm, kReadWrite, "command_kd_scale"},
    RegisterInfo{reg::kCommandMaximumTorque, Scaling::kTorque, kReadWrite, "command_maximum_torque"},
    RegisterInfo{reg::kCommandStopPosition, Scaling::kPosition, kReadWrite, "command_stop_position"},
    RegisterInfo{reg::kCommandTimeout, Scaling::kTime, kReadWrite, "command_timeout"},
    RegisterInfo{reg::kCommandVelocityLimit, Scaling::kVelocity, kReadWrite, "command_velocity_limit"},
    RegisterInfo{reg::kCommandAccelLimit, Scaling::kAcceleration, kReadWrite, "command_accel_limit"},
    RegisterInfo{reg::kCommandFixedVoltageOverride, Scaling::kVoltage, kReadWrite, "fixed_voltage_override"},
    RegisterInfo{reg::kCommandIlimitScale, Scaling::kPwm, kReadWrite, "command_ilimit_scale"},
    RegisterInfo{reg::kCommandFixedCurrentOverride, Scaling::kCurrent, kReadWrite, "fixed_current_override"},
    RegisterInfo{reg::kCommandIgnorePositionBounds, Scaling::kInt, kReadWrite, "ignore_position_bounds"},
    RegisterInfo{reg::kControlTorqueP, Scaling::kTorque, kReadable, "control_torque_p"},
    RegisterInfo{reg::kControlTorqueI, Scaling::kTorque, kReadable, "control_torque_i"},
    RegisterInfo{reg::kControlTorqueD, Scaling::kTorque, kReadable, "control_torque_d"},
    RegisterInfo{reg::kControlTorqueFeedforward, Scaling::kTorque, kReadable, "control_torque_feedforward"},
    RegisterInfo{reg::kControlTorqueTotal, Scaling::kTorque, kReadable, "control_torque_total"},
    RegisterInfo{reg::kControlPosition, Scaling::kPosition, kReadable, "control_position"},
    RegisterInfo{reg::kControlVelocity, Scaling::kVelocity, kReadable, "control_velocity"},
    RegisterInfo{reg::kControlTorque, Scaling::kTorque, kReadable, "control_torque"},
    RegisterInfo{reg::kPositionError, Scaling::kPosition, kReadable, "position_error"},
    RegisterInfo{reg::kVelocityError, Scaling::kVelocity, kReadable, "velocity_error"},
    RegisterInfo{reg::kTorqueError, Scaling::kTorque, kReadable, "torque_error"},
    RegisterInfo{reg::kStayWithinLower, Scaling::kPosition, kReadWrite, "stay_within_lower"},
    RegisterInfo{reg::kStayWithinUpper, Scaling::kPosition, kReadWrite, "stay_within_upper"},
    RegisterInfo{reg::kStayWithinFeedforwardTorque, Scaling::kTorque, kReadWrite,
                 "stay_within_feedforward_torque"},
    RegisterInfo{reg::kStayWithinKpScale, Scaling::kPwm, kReadWrite, "stay_within_kp_scale"},
    RegisterInfo{reg::kStayWithinKdScale, Scaling::kPwm, kReadWrite, "stay_within_kd_scale"},
    RegisterInfo{reg::kStayWithinMaximumTorque, Scaling::kTorque, kReadWrite, "stay_within_maximum_torque"},
    RegisterInfo{reg::kStayWithinTimeout, Scaling::kTime, kReadWrite, "stay_within_timeout"},
    RegisterInfo{reg::kStayWithinIlimitScale, Scaling::kPwm, kReadWrite, "stay_within_ilimit_scale"},
    RegisterInfo{reg::kStayWithinIgnorePositionBounds, Scaling::kInt, kReadWrite,
                 "stay_within_ignore_position_bounds"},
    RegisterInfo{reg::kEncoder0Position, Scaling::kPosition, kReadable, "encoder0_position"},
    RegisterInfo{reg::kEncoder0Velocity, Scaling::kVelocity, kReadable, "encoder0_velocity"},
    RegisterInfo{reg::kEncoder1Position, Scaling::kPosition, kReadable, "encoder1_position"},
    RegisterInfo{reg::kEncoder1Velocity, Scaling::kVelocity, kReadable, "encoder1_velocity"},
    RegisterInfo{reg::kEncoder2Position, Scaling::kPosition, kReadable, "encoder2_position"},
    RegisterInfo{reg::kEncoder2Velocity, Scaling::kVelocity, kReadable, "encoder2_velocity"},
    RegisterInfo{reg::kEncoderValidity, Scaling::kInt, kReadable, "encoder_validity"},
    RegisterInfo{reg::kModelNumber, Scaling::kInt, kReadable, "model_number"},
    RegisterInfo{reg::kFirmwareVersion, Scaling::kInt, kReadable, "firmware_version"},
    RegisterInfo{reg::kRegisterMapVersion, Scaling::kInt, kReadable, "register_map_version"},
    RegisterInfo{reg::kMultiplexId, Scaling::kInt, kReadWrite, "multiplex_id"},
    RegisterInfo{reg::kSetOutputNearest, Scaling::kPosition, kWritable, "set_output_nearest"},
    RegisterInfo{reg::kSetOutputExact, Scaling::kPosition, kWritable, "set_output_exact"},
    RegisterInfo{reg::kRequireReindex, Scaling::kInt, kWritable, "require_reindex"},
    RegisterInfo{reg::kRecapturePositionVelocity, Scaling::kInt, kWritable, "recapture_position_velocity"},
};

// nullptr for a register focrt does not know.
[[nodiscard]] constexpr const RegisterInfo* find_register(std::uint32_t number) {
  const auto it = std::lower_bound(kRegisterMap.begin(), kRegisterMap.end(), number,
                                   [](const RegisterInfo& r, std::uint32_t n) { return r.number < n; });
  if (it == kRegisterMap.end() || it->number != number) return nullptr;
  return &*it;
}

// Scaling of a known register; kInt for an unknown one (so a client can still read it raw).
[[nodiscard]] constexpr Scaling scaling_of(std::uint32_t number) {
  const RegisterInfo* r = find_register(number);
  return r != nullptr ? r->scaling : Scaling::kInt;
}

}  // namespace focrt::protocol
