// Host-side (client) helpers for the moteus register protocol: command builders (stop, brake,
// position/impedance, d/q current, query with a resolution chosen per register) that append subframes to a
// FrameWriter, and a reply parser that turns a servo's reply frame into a typed ServoState. A builder either
// appends its whole command or leaves the frame untouched and returns false. These functions never talk
// to a bus and never invent values: a register the servo did not report stays NaN / empty.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>

#include "focrt/protocol/frame_parser.hpp"
#include "focrt/protocol/frame_writer.hpp"
#include "focrt/protocol/mode.hpp"
#include "focrt/protocol/registers.hpp"

namespace focrt::protocol {

enum class Resolution : std::uint8_t { kIgnore, kInt8, kInt16, kInt32, kFloat };

[[nodiscard]] constexpr ValueType to_value_type(Resolution r) {
  switch (r) {
    case Resolution::kInt8:
      return ValueType::kInt8;
    case Resolution::kInt16:
      return ValueType::kInt16;
    case Resolution::kInt32:
      return ValueType::kInt32;
    default:
      return ValueType::kFloat;
  }
}

template <typename T = double>
struct PositionCommand {
  // nullopt = register not sent (the servo uses its documented default). A value may be NaN, which is sent
  // and means what moteus documents for that register (e.g. position NaN = "hold the current position").
  std::optional<T> position_rev;
  std::optional<T> velocity_rev_s;
  std::optional<T> feedforward_torque_Nm;
  std::optional<T> kp_scale;
  std::optional<T> kd_scale;
  std::optional<T> maximum_torque_Nm;
  std::optional<T> stop_position_rev;
  std::optional<T> watchdog_timeout_s;
  std::optional<T> velocity_limit_rev_s;
  std::optional<T> accel_limit_rev_s2;
};

struct PositionFormat {
  Resolution position = Resolution::kFloat;
  Resolution velocity = Resolution::kFloat;
  Resolution feedforward_torque = Resolution::kFloat;
  Resolution kp_scale = Resolution::kFloat;
  Resolution kd_scale = Resolution::kFloat;
  Resolution maximum_torque = Resolution::kFloat;
  Resolution stop_position = Resolution::kFloat;
  Resolution watchdog_timeout = Resolution::kFloat;
  Resolution velocity_limit = Resolution::kFloat;
  Resolution accel_limit = Resolution::kFloat;
};

template <typename T = double>
struct CurrentCommand {
  std::optional<T> q_current_A;
  std::optional<T> d_current_A;
};

struct CurrentFormat {
  Resolution q_current = Resolution::kFloat;
  Resolution d_current = Resolution::kFloat;
};

// Which telemetry registers a query asks for, and at what resolution (kIgnore = not asked).
struct QueryFormat {
  Resolution mode = Resolution::kInt8;
  Resolution position = Resolution::kFloat;
  Resolution velocity = Resolution::kFloat;
  Resolution torque = Resolution::kFloat;
  Resolution q_current = Resolution::kIgnore;
  Resolution d_current = Resolution::kIgnore;
  Resolution abs_position = Resolution::kIgnore;
  Resolution power = Resolution::kIgnore;
  Resolution motor_temperature = Resolution::kIgnore;
  Resolution trajectory_complete = Resolution::kIgnore;
  Resolution home_state = Resolution::kIgnore;
  Resolution voltage = Resolution::kInt8;
  Resolution temperature = Resolution::kInt8;
  Resolution fault = Resolution::kInt8;
};

template <typename T = double>
struct ServoState {
  std::optional<std::int32_t> mode;
  T position_rev = std::numeric_limits<T>::quiet_NaN();
  T velocity_rev_s = std::numeric_limits<T>::quiet_NaN();
  T torque_Nm = std::numeric_limits<T>::quiet_NaN();
  T q_current_A = std::numeric_limits<T>::quiet_NaN();
  T d_current_A = std::numeric_limits<T>::quiet_NaN();
  T abs_position_rev = std::numeric_limits<T>::quiet_NaN();
  T power_W = std::numeric_limits<T>::quiet_NaN();
  T motor_temperature_C = std::numeric_limits<T>::quiet_NaN();
  std::optional<std::int32_t> trajectory_complete;
  std::optional<std::int32_t> home_state;
  T voltage_V = std::numeric_limits<T>::quiet_NaN();
  T temperature_C = std::numeric_limits<T>::quiet_NaN();
  std::optional<std::int32_t> fault;
  std::uint16_t read_errors = 0;   // read-error subframes in the reply
  std::uint16_t write_errors = 0;  // write-error subframes in the reply
};

namespace detail {

template <typename T>
struct RegisterSlot {
  std::uint16_t reg = 0;
  Resolution resolution = Resolution::kIgnore;
  std::optional<T> value;  // for writes; reads leave it empty
};

// Appends write blocks for slots that carry a value, one block per run of consecutive registers sharing a
// resolution (fewer header bytes, as moteus clients do).
template <typename T, std::size_t N>
[[nodiscard]] bool add_write_runs(FrameWriter& w, const std::array<RegisterSlot<T>, N>& slots) {
  std::array<Value, N> run{};
  std::size_t n = 0;
  std::uint32_t run_start = 0;
  Resolution run_res = Resolution::kIgnore;
  auto flush = [&]() -> bool {
    const bool ok =
        n == 0 || w.add_values(BlockKind::kWrite, run_start, std::span<const Value>(run.data(), n));
    n = 0;
    return ok;
  };
  for (const auto& s : slots) {
    const bool present = s.value.has_value() && s.resolution != Resolution::kIgnore;
    if (!present) {
      if (!flush()) return false;
      continue;
    }
    if (n > 0 && (s.resolution != run_res || static_cast<std::size_t>(s.reg) != run_start + n)) {
      if (!flush()) return false;
    }
    if (n == 0) {
      run_start = s.reg;
      run_res = s.resolution;
    }
    run[n++] = encode_value<T>(scaling_of(s.reg), to_value_type(s.resolution), *s.value);
  }
  return flush();
}

template <std::size_t N>
[[nodiscard]] bool add_read_runs(FrameWriter& w, const std::array<RegisterSlot<double>, N>& slots) {
  std::uint32_t n = 0;
  std::uint32_t run_start = 0;
  Resolution run_res = Resolution::kIgnore;
  auto flush = [&]() -> bool {
    const bool ok = n == 0 || w.add_read(to_value_type(run_res), run_start, n);
    n = 0;
    return ok;
  };
  for (const auto& s : slots) {
    if (s.resolution == Resolution::kIgnore) {
      if (!flush()) return false;
      continue;
    }
    if (n > 0 && (s.resolution != run_res || static_cast<std::size_t>(s.reg) != run_start + n)) {
      if (!flush()) return false;
    }
    if (n == 0) {
      run_start = s.reg;
      run_res = s.resolution;
    }
    ++n;
  }
  return flush();
}

[[nodiscard]] inline bool add_mode(FrameWriter& w, Mode mode) {
  return w.add_value(BlockKind::kWrite, reg::kMode, Value::int8(static_cast<std::int8_t>(mode)));
}

}  // namespace detail

[[nodiscard]] inline bool add_stop(FrameWriter& w) {
  return detail::add_mode(w, Mode::kStopped);
}
[[nodiscard]] inline bool add_brake(FrameWriter& w) {
  return detail::add_mode(w, Mode::kBrake);
}

// Mode write first (moteus resets the command to defaults on it), then registers 0x020..0x029.
template <typename T>
[[nodiscard]] bool add_position(FrameWriter& w, const PositionCommand<T>& c, const PositionFormat& f = {}) {
  using S = detail::RegisterSlot<T>;
  const std::array<S, 10> slots{
      S{reg::kCommandPosition, f.position, c.position_rev},
      S{reg::kCommandVelocity, f.velocity, c.velocity_rev_s},
      S{reg::kCommandFeedforwardTorque, f.feedforward_torque, c.feedforward_torque_Nm},
      S{reg::kCommandKpScale, f.kp_scale, c.kp_scale},
      S{reg::kCommandKdScale, f.kd_scale, c.kd_scale},
      S{reg::kCommandMaximumTorque, f.maximum_torque, c.maximum_torque_Nm},
      S{reg::kCommandStopPosition, f.stop_position, c.stop_position_rev},
      S{reg::kCommandTimeout, f.watchdog_timeout, c.watchdog_timeout_s},
      S{reg::kCommandVelocityLimit, f.velocity_limit, c.velocity_limit_rev_s},
      S{reg::kCommandAccelLimit, f.accel_limit, c.accel_limit_rev_s2},
  };
  FrameWriter trial = w;
  if (!detail::add_mode(trial, Mode::kPosition) || !detail::add_write_runs(trial, slots)) return false;
  w = trial;
  return true;
}

template <typename T>
[[nodiscard]] bool add_current(FrameWriter& w, const CurrentCommand<T>& c, const CurrentFormat& f = {}) {
  using S = detail::RegisterSlot<T>;
  const std::array<S, 2> slots{
      S{reg::kCommandQCurrent, f.q_current, c.q_current_A},
      S{reg::kCommandDCurrent, f.d_current, c.d_current_A},
  };
  FrameWriter trial = w;
  if (!detail::add_mode(trial, Mode::kCurrent) || !detail::add_write_runs(trial, slots)) return false;
  w = trial;
  return true;
}

[[nodiscard]] inline bool add_query(FrameWriter& w, const QueryFormat& q = {}) {
  using S = detail::RegisterSlot<double>;
  const std::array<S, 14> slots{
      S{reg::kMode, q.mode, {}},
      S{reg::kPosition, q.position, {}},
      S{reg::kVelocity, q.velocity, {}},
      S{reg::kTorque, q.torque, {}},
      S{reg::kQCurrent, q.q_current, {}},
      S{reg::kDCurrent, q.d_current, {}},
      S{reg::kAbsPosition, q.abs_position, {}},
      S{reg::kPower, q.power, {}},
      S{reg::kMotorTemperature, q.motor_temperature, {}},
      S{reg::kTrajectoryComplete, q.trajectory_complete, {}},
      S{reg::kHomeState, q.home_state, {}},
      S{reg::kVoltage, q.voltage, {}},
      S{reg::kTemperature, q.temperature, {}},
      S{reg::kFault, q.fault, {}},
  };
  FrameWriter trial = w;
  if (!detail::add_read_runs(trial, slots)) return false;
  w = trial;
  return true;
}

// Value of register `number` in the reply subframes of a parsed frame, in physical units; nullopt if absent.
template <typename T>
[[nodiscard]] std::optional<T> find_reply_value(const ParsedFrame& f, std::uint32_t number) {
  for (const Operation& op : f.operations()) {
    if (op.kind != OpKind::kReply || number < op.start || number - op.start >= op.count) continue;
    return decode_value<T>(scaling_of(number), f.value(op, number - op.start));
  }
  return std::nullopt;
}

namespace detail {

// The register each ServoState field is read from: physical values, and whole numbers (mode, flags, fault).
template <typename T>
struct ReplyValue {
  std::uint32_t reg;
  T ServoState<T>::*field;
};
template <typename T>
struct ReplyInteger {
  std::uint32_t reg;
  std::optional<std::int32_t> ServoState<T>::*field;
};
template <typename T>
inline constexpr ReplyValue<T> kReplyValues[] = {
    {reg::kPosition, &ServoState<T>::position_rev},
    {reg::kVelocity, &ServoState<T>::velocity_rev_s},
    {reg::kTorque, &ServoState<T>::torque_Nm},
    {reg::kQCurrent, &ServoState<T>::q_current_A},
    {reg::kDCurrent, &ServoState<T>::d_current_A},
    {reg::kAbsPosition, &ServoState<T>::abs_position_rev},
    {reg::kPower, &ServoState<T>::power_W},
    {reg::kMotorTemperature, &ServoState<T>::motor_temperature_C},
    {reg::kVoltage, &ServoState<T>::voltage_V},
    {reg::kTemperature, &ServoState<T>::temperature_C},
};
template <typename T>
inline constexpr ReplyInteger<T> kReplyIntegers[] = {
    {reg::kMode, &ServoState<T>::mode},
    {reg::kTrajectoryComplete, &ServoState<T>::trajectory_complete},
    {reg::kHomeState, &ServoState<T>::home_state},
    {reg::kFault, &ServoState<T>::fault},
};

}  // namespace detail

// Fills `out` from a reply frame; registers not present keep their previous value (NaN / empty when `out`
// is fresh). Returns the parse status: on a malformed frame `out` is not touched.
template <typename T>
ParseStatus parse_servo_reply(std::span<const std::uint8_t> payload, ServoState<T>& out) {
  ParsedFrame f;
  const ParseStatus st = f.parse(payload);
  if (!st.ok()) return st;
  auto as_int = [](T x) -> std::optional<std::int32_t> {
    if (!(x >= T(-2147483648.0) && x < T(2147483648.0))) return std::nullopt;  // NaN or beyond int32
    return static_cast<std::int32_t>(x);
  };
  for (const Operation& op : f.operations()) {
    if (op.kind == OpKind::kReadError) ++out.read_errors;
    if (op.kind == OpKind::kWriteError) ++out.write_errors;
    if (op.kind != OpKind::kReply) continue;
    for (std::uint32_t i = 0; i < op.count; ++i) {
      const std::uint32_t number = op.start + i;
      const T x = decode_value<T>(scaling_of(number), f.value(op, i));
      for (const auto& r : detail::kReplyValues<T>) {
        if (r.reg == number) out.*r.field = x;
      }
      for (const auto& r : detail::kReplyIntegers<T>) {
        if (r.reg == number) out.*r.field = as_int(x);
      }
    }
  }
  return st;
}

}  // namespace focrt::protocol
