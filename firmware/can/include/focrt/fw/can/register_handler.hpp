// The firmware's moteus register map: the handler libs/protocol's RegisterServer calls for each register
// of a received frame. Writes assemble the next ServoCommand (a write of the mode register first resets it
// to the defaults, as moteus does); end_frame() hands the finished command to the servo through its double
// buffer, which the ISR swaps in at its next period boundary. Reads answer from one consistent status copy
// taken at the start of the frame. Every written value passes the range checks of command_limits.hpp: a
// command outside them never reaches the servo. Main loop only; it must never touch ISR state directly.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "focrt/fw/can/command_limits.hpp"
#include "focrt/fw/command.hpp"
#include "focrt/fw/config.hpp"
#include "focrt/fw/modes.hpp"
#include "focrt/protocol/register_server.hpp"
#include "focrt/protocol/registers.hpp"

namespace focrt::fw::can {

// Identification registers (0x100..0x102). The register-map version is the moteus one whose numbering
// and scalings focrt follows.
inline constexpr std::int32_t kModelNumber = 0x0f0c;  // "focrt"
inline constexpr std::int32_t kFirmwareVersion = 0x000100;
inline constexpr std::int32_t kRegisterMapVersion = 5;

// What a servo must offer the CAN side (the firmware Servo does; so does anything wrapping it).
template <class S, typename T>
concept CanServo = requires(S& s, const ServoCommand<T>& c, const ServoConfig<T>& cfg, const char* key,
                            float value) {
  s.command(c);
  { s.status() } -> std::same_as<ServoStatus<T>>;
  { s.config() } -> std::convertible_to<const ServoConfig<T>&>;
  { s.configure(cfg) } -> std::same_as<bool>;
  { s.set_config_value(key, value) } -> std::same_as<ConfigSetResult>;
};

template <class ServoT, typename T = float>
requires CanServo<ServoT, T>
class ServoRegisterHandler {
 public:
  ServoRegisterHandler(ServoT& servo, std::uint8_t own_id) : servo_(servo), own_id_(own_id) {
    refresh_limits();
  }

  // Not RT: re-derive the bounds after the configuration changed.
  void refresh_limits() { limits_ = command_limits(servo_.config()); }
  [[nodiscard]] const CommandLimits<T>& limits() const { return limits_; }
  [[nodiscard]] std::uint8_t own_id() const { return own_id_; }

  // The last command handed to the servo, and how many were.
  [[nodiscard]] const ServoCommand<T>& command() const { return command_; }
  [[nodiscard]] std::uint32_t commands_published() const { return published_; }

  void begin_frame() {
    status_ = servo_.status();
    pending_ = command_;
    command_written_ = false;
  }

  void end_frame() {
    if (!command_written_) return;  // a frame of reads only is not a command (and feeds no watchdog)
    command_ = pending_;
    servo_.command(command_);
    ++published_;
  }

  // 0 = applied; otherwise a protocol::register_error code. `value` is finite or NaN (the server
  // refuses ±inf and values beyond the register's encodable range before they get here).
  std::uint32_t write_register(std::uint16_t reg, T value) {
    namespace r = protocol::reg;
    namespace e = protocol::register_error;
    const bool nan = std::isnan(value);
    ServoCommand<T>& c = pending_;
    std::uint32_t err = 0;
    switch (reg) {
      case r::kMode: {
        if (nan || !commandable(value)) return e::kRejected;
        c = ServoCommand<T>{};  // moteus: writing the mode resets the command to its defaults
        c.mode = static_cast<Mode>(static_cast<int>(value));
        break;
      }
      case r::kCommandQCurrent:
      case r::kCommandDCurrent: {
        if (nan) return e::kRejected;  // unspecified means 0: a client that means 0 sends 0
        const T v = clamp_magnitude(value, limits_.max_current_A);
        (reg == r::kCommandQCurrent ? c.i_q_A : c.i_d_A) = v;
        break;
      }
      case r::kDVoltage:
      case r::kQVoltage: {
        if (nan) return e::kRejected;
        const T v = clamp_magnitude(value, limits_.max_voltage_V);
        (reg == r::kDVoltage ? c.v_d_V : c.v_q_V) = v;
        break;
      }
      case r::kCommandPosition:
        c.position_rev = value;  // NaN: hold wherever the control position is (velocity mode)
        break;
      case r::kCommandVelocity:
        c.velocity_rev_s = nan ? T(0) : clamp_magnitude(value, limits_.max_velocity_rev_s);
        break;
      case r::kCommandFeedforwardTorque:
        c.feedforward_Nm = nan ? T(0) : clamp_magnitude(value, limits_.max_torque_Nm);
        break;
      case r::kCommandKpScale:
      case r::kCommandKdScale: {
        if (!nan && value < T(0)) return e::kRejected;
        const T v = nan ? T(1) : std::fmin(value, limits_.max_scale);
        (reg == r::kCommandKpScale ? c.kp_scale : c.kd_scale) = v;
        break;
      }
      case r::kCommandMaximumTorque:
        if (!nan && value < T(0)) return e::kRejected;
        c.max_torque_Nm = nan ? value : std::fmin(value, limits_.max_torque_Nm);
        break;
      case r::kCommandTimeout:
        // moteus: 0 = the configured default, NaN = no timeout. The servo's encoding: negative = default.
        if (!nan && value < T(0)) return e::kRejected;
        c.watchdog_timeout_s = nan ? value : (value == T(0) ? T(-1) : value);
        break;
      case r::kCommandVelocityLimit:
        // moteus: NaN = the configured default, negative = no limit (here: servo.max_velocity).
        if (!nan && value == T(0)) return e::kRejected;
        c.velocity_limit_rev_s =
            nan ? value
                : (value < T(0) ? limits_.max_velocity_rev_s : std::fmin(value, limits_.max_velocity_rev_s));
        break;
      case r::kCommandAccelLimit:
        if (!nan && value == T(0)) return e::kRejected;
        c.accel_limit_rev_s2 = nan ? value : (value < T(0) ? std::numeric_limits<T>::infinity() : value);
        break;
      case r::kCommandStopPosition:
      case r::kCommandFixedVoltageOverride:
      case r::kCommandFixedCurrentOverride:
        // "not set" is what the servo does anyway; a set value asks for a feature it does not have.
        if (!nan) err = e::kUnsupported;
        break;
      case r::kCommandIlimitScale:
        if (!nan && value != T(1)) err = e::kUnsupported;
        break;
      case r::kCommandIgnorePositionBounds:
        break;  // the servo has no position bounds, so ignoring them changes nothing
      default:
        return e::kUnsupported;
    }
    if (err == 0) command_written_ = true;
    return err;
  }

  [[nodiscard]] protocol::ReadResult<T> read_register(std::uint16_t reg) const {
    namespace r = protocol::reg;
    const ServoStatus<T>& s = status_;
    const ServoCommand<T>& c = pending_;
    auto ok = [](T v) { return protocol::ReadResult<T>{v, 0}; };
    switch (reg) {
      case r::kMode:
        return ok(T(static_cast<int>(s.mode)));
      case r::kPosition:
        return ok(s.position_rev);
      case r::kVelocity:
        return ok(s.velocity_rev_s);
      case r::kTorque:
        return ok(s.torque_Nm);
      case r::kQCurrent:
        return ok(s.i_q_A);
      case r::kDCurrent:
        return ok(s.i_d_A);
      case r::kPower:  // amplitude-invariant dq: P = 3/2 (v_d i_d + v_q i_q)
        return ok(T(1.5) * (s.v_d_V * s.i_d_A + s.v_q_V * s.i_q_A));
      case r::kMotorTemperature:
        return ok(s.motor_temperature_estimate_C);
      case r::kTrajectoryComplete:
        return ok(s.trajectory_complete ? T(1) : T(0));
      case r::kVoltage:
        return ok(s.vbus_V);
      case r::kTemperature:
        return ok(s.temperature_C);
      case r::kFault:
        // moteus: the fault code in mode 1, otherwise the limit (96..) that is holding the output back.
        return ok(T(s.mode == Mode::kFault ? static_cast<int>(s.fault) : static_cast<int>(s.limit)));
      case r::kDVoltage:
        return ok(s.v_d_V);
      case r::kQVoltage:
        return ok(s.v_q_V);
      case r::kCommandQCurrent:
        return ok(c.i_q_A);
      case r::kCommandDCurrent:
        return ok(c.i_d_A);
      case r::kCommandPosition:
        return ok(c.position_rev);
      case r::kCommandVelocity:
        return ok(c.velocity_rev_s);
      case r::kCommandFeedforwardTorque:
        return ok(c.feedforward_Nm);
      case r::kCommandKpScale:
        return ok(c.kp_scale);
      case r::kCommandKdScale:
        return ok(c.kd_scale);
      case r::kCommandMaximumTorque:
        return ok(c.max_torque_Nm);
      case r::kCommandTimeout:
        return ok(c.watchdog_timeout_s < T(0) ? T(0) : c.watchdog_timeout_s);
      case r::kCommandVelocityLimit:
        return ok(c.velocity_limit_rev_s);
      case r::kCommandAccelLimit:
        return ok(std::isinf(c.accel_limit_rev_s2) ? T(-1) : c.accel_limit_rev_s2);
      case r::kControlTorqueTotal:
      case r::kControlTorque:
        return ok(s.torque_cmd_Nm);
      case r::kControlPosition:
        return ok(s.control_position_rev);
      case r::kControlVelocity:
        return ok(s.control_velocity_rev_s);
      case r::kPositionError:  // moteus: sensed minus control
        return ok(s.position_rev - s.control_position_rev);
      case r::kVelocityError:
        return ok(s.velocity_rev_s - s.control_velocity_rev_s);
      case r::kTorqueError:
        return ok(s.torque_Nm - s.torque_cmd_Nm);
      case r::kModelNumber:
        return ok(T(kModelNumber));
      case r::kFirmwareVersion:
        return ok(T(kFirmwareVersion));
      case r::kRegisterMapVersion:
        return ok(T(kRegisterMapVersion));
      case r::kMultiplexId:
        return ok(T(own_id_));
      default:
        return {T(0), protocol::register_error::kUnsupported};
    }
  }

 private:
  static bool commandable(T v) {
    if (!(v >= T(0) && v <= T(255)) || v != std::floor(v)) return false;
    switch (static_cast<int>(v)) {
      case static_cast<int>(Mode::kStopped):
      case static_cast<int>(Mode::kVoltageDq):
      case static_cast<int>(Mode::kCurrent):
      case static_cast<int>(Mode::kPosition):
      case static_cast<int>(Mode::kZeroVelocity):
      case static_cast<int>(Mode::kBrake):
        return true;
      default:
        return false;
    }
  }

  ServoT& servo_;
  std::uint8_t own_id_;
  CommandLimits<T> limits_{};
  ServoStatus<T> status_{};
  ServoCommand<T> pending_{};
  ServoCommand<T> command_{};
  bool command_written_ = false;
  std::uint32_t published_ = 0;
};

}  // namespace focrt::fw::can
