#include "focrt/transport/frames.hpp"

#include <cmath>
#include <optional>

#include "focrt/protocol/can_id.hpp"

namespace focrt::transport {

namespace {

using interfaces::MotorMode;
using protocol::Resolution;

// A sent value or "not sent": the builders skip empty optionals.
std::optional<double> positive_or_nan(double v) {
  if (std::isnan(v) || v > 0.0) return v;
  return std::nullopt;
}

bool add_zero_velocity(protocol::FrameWriter& w) {
  return w.add_value(protocol::BlockKind::kWrite, protocol::reg::kMode,
                     protocol::Value::int8(static_cast<std::int8_t>(protocol::Mode::kZeroVelocity)));
}

bool add_command(protocol::FrameWriter& w, const interfaces::MotorCommand& c, const JointMapping& m,
                 const WireFormat& f) {
  switch (c.mode) {
    case MotorMode::kStopped:
      return protocol::add_stop(w);
    case MotorMode::kBrake:
      return protocol::add_brake(w);
    case MotorMode::kZeroVelocity:
      return add_zero_velocity(w);
    case MotorMode::kPosition: {
      protocol::PositionCommand<double> p;
      p.position_rev = motor_rev_from_joint_rad(m, c.position_rad);
      p.velocity_rev_s = motor_rev_s_from_joint_rad_s(m, c.velocity_rad_s);
      p.feedforward_torque_Nm = motor_torque_from_joint_Nm(m, c.feedforward_torque_Nm);
      p.kp_scale = c.kp_scale;
      p.kd_scale = c.kd_scale;
      if (const auto t = positive_or_nan(c.max_torque_Nm)) {
        p.maximum_torque_Nm = std::isnan(*t) ? *t : motor_torque_limit_from_joint_Nm(m, *t);
      }
      p.watchdog_timeout_s = positive_or_nan(c.watchdog_timeout_s);
      protocol::PositionFormat pf = f.position;
      // int16 scales stop at ±1: a stronger scale goes as float rather than being clipped on the wire.
      if (!(std::fabs(c.kp_scale) <= 1.0) || !(std::fabs(c.kd_scale) <= 1.0)) {
        pf.kp_scale = Resolution::kFloat;
        pf.kd_scale = Resolution::kFloat;
      }
      return protocol::add_position(w, p, pf);
    }
    case MotorMode::kCurrent: {
      protocol::CurrentCommand<double> cc;
      cc.q_current_A = c.q_current_A;
      cc.d_current_A = c.d_current_A;
      return protocol::add_current(w, cc, f.current);
    }
    default:
      return false;
  }
}

void finish_frame(protocol::FrameWriter& w, std::uint32_t id, can::Frame& out) {
  const auto payload = w.finish();
  out = can::Frame{};
  out.id = id;
  out.extended = protocol::needs_extended_frame(id);
  out.fd = true;
  out.brs = true;
  out.len = static_cast<std::uint8_t>(payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) out.data[i] = payload[i];
}

// The transport's wire format with every register at resolution r: all command registers, and the query's
// three read runs: 0x000..0x005 (mode .. d current), 0x00a (motor temperature), 0x00d..0x00f (voltage,
// board temperature, fault). Trajectory-complete and home state are not asked: nothing on the host uses
// them, and focrt firmware has no home state (it would answer with a read error, 3 bytes per reply).
WireFormat wire_format_at(Resolution r) {
  WireFormat f;
  protocol::PositionFormat& p = f.position;
  p.position = r;
  p.velocity = r;
  p.feedforward_torque = r;
  p.kp_scale = r;
  p.kd_scale = r;
  p.maximum_torque = r;
  p.stop_position = r;
  p.watchdog_timeout = r;
  p.velocity_limit = r;
  p.accel_limit = r;
  f.current.q_current = r;
  f.current.d_current = r;
  protocol::QueryFormat& q = f.query;
  q.mode = r;
  q.position = r;
  q.velocity = r;
  q.torque = r;
  q.q_current = r;
  q.d_current = r;
  q.abs_position = Resolution::kIgnore;
  q.power = Resolution::kIgnore;
  q.motor_temperature = r;
  q.trajectory_complete = Resolution::kIgnore;
  q.home_state = Resolution::kIgnore;
  q.voltage = r;
  q.temperature = r;
  q.fault = r;
  return f;
}

}  // namespace

WireFormat compact_wire_format() {
  return wire_format_at(Resolution::kInt16);
}

WireFormat float_wire_format() {
  return wire_format_at(Resolution::kFloat);
}

std::uint32_t request_can_id(std::uint8_t host_id, std::uint8_t motor_id) {
  return protocol::make_can_id({host_id, motor_id, true, 0});
}

bool build_cycle_frame(const interfaces::MotorCommand* cmd, const JointMapping& m, std::uint8_t host_id,
                       std::uint8_t motor_id, const WireFormat& format, can::Frame& out) {
  protocol::FrameWriter w;
  bool command_ok = true;
  if (cmd != nullptr) {
    command_ok = add_command(w, *cmd, m, format);
    if (!command_ok) w.clear();
  }
  if (!protocol::add_query(w, format.query)) {
    // Cannot happen with the shipped formats (a command plus the query fit 64 bytes); never send a command
    // without its query, so fall back to the query alone.
    w.clear();
    (void)protocol::add_query(w, format.query);
    command_ok = false;
  }
  finish_frame(w, request_can_id(host_id, motor_id), out);
  return command_ok;
}

void build_stop_frame(std::uint8_t host_id, std::uint8_t motor_id, can::Frame& out) {
  protocol::FrameWriter w;
  (void)protocol::add_stop(w);
  finish_frame(w, request_can_id(host_id, motor_id), out);
}

bool apply_reply(std::span<const std::uint8_t> payload, const JointMapping& m, interfaces::MotorState& out) {
  protocol::ServoState<double> s;
  if (!protocol::parse_servo_reply(payload, s).ok() || !s.mode) return false;
  out.mode = static_cast<MotorMode>(static_cast<std::uint8_t>(*s.mode));
  out.fault = s.fault ? static_cast<std::uint8_t>(*s.fault) : 0;
  auto keep = [](double fresh, double old) { return std::isnan(fresh) ? old : fresh; };
  if (!std::isnan(s.position_rev)) out.position_rad = joint_rad_from_motor_rev(m, s.position_rev);
  if (!std::isnan(s.velocity_rev_s)) out.velocity_rad_s = joint_rad_s_from_motor_rev_s(m, s.velocity_rev_s);
  if (!std::isnan(s.torque_Nm)) out.torque_Nm = joint_torque_from_motor_Nm(m, s.torque_Nm);
  out.q_current_A = keep(s.q_current_A, out.q_current_A);
  out.d_current_A = keep(s.d_current_A, out.d_current_A);
  out.voltage_V = keep(s.voltage_V, out.voltage_V);
  out.motor_temp_C = keep(s.motor_temperature_C, out.motor_temp_C);
  out.board_temp_C = keep(s.temperature_C, out.board_temp_C);
  return true;
}

}  // namespace focrt::transport
