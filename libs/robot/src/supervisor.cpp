#include "focrt/robot/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "focrt/foc/motor_constants.hpp"

namespace focrt::robot {
namespace {

using interfaces::FaultReason;
using interfaces::JointCommandMode;
using interfaces::MotorMode;
using interfaces::SupervisorState;

bool finite(double v) {
  return std::isfinite(v);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
rt::Result<Supervisor> Supervisor::create(const config::Deployment& d, double rate_hz) {
  using R = rt::Result<Supervisor>;
  if (!(rate_hz > 0.0)) return R::failure("supervisor: rate must be positive");
  if (d.motors.size() > interfaces::kMaxMotors) return R::failure("supervisor: too many motors");
  Supervisor s;
  const config::SupervisorConfig& c = d.supervisor;
  s.safe_action_ = c.safe_action;
  s.damping_kd_scale_ = c.damping_kd_scale;
  s.command_timeout_s_ = c.command_timeout_s;
  s.max_winding_temp_C_ = c.max_winding_temp_C;
  s.thermal_enabled_ = c.thermal_model;
  s.stale_cycles_limit_ = static_cast<std::uint32_t>(std::max(1, c.stale_cycles_limit));
  // A heartbeat is late once more whole cycles than the timeout holds have passed without it.
  s.heartbeat_timeout_cycles_ =
      static_cast<std::uint32_t>(std::max(1.0, std::ceil(c.heartbeat_timeout_s * rate_hz - 1e-9)));
  s.heartbeat_timeout_ns_ = static_cast<std::int64_t>(c.heartbeat_timeout_s * 1e9);
  s.count_ = d.motors.size();
  for (std::size_t i = 0; i < d.motors.size(); ++i) {
    const config::MotorConfig& m = d.motors[i];
    if (!m.firmware.empty()) s.needs_config_ = true;
    Motor& mo = s.motors_[i];
    MotorLimits& l = mo.limits;
    l.id = static_cast<std::uint8_t>(m.id);
    // MotorStates and MotorCommands are in joint units (the transport converts at the bus:
    // libs/transport/units.hpp), so every value is used as it comes; the gear enters only the
    // current → torque limit.
    l.gear_ratio = m.gear_ratio;
    l.position_min_rad = m.position_min_rad;
    l.position_max_rad = m.position_max_rad;
    l.velocity_limit_rad_s = m.velocity_limit_rad_s;
    l.torque_limit_Nm = m.torque_limit_Nm;
    l.current_limit_A = m.current_limit_A;
    // Torque constant and thermal model from the motor's firmware settings (the firmware's defaults where
    // the deployment sets nothing): the constants the controller itself runs with. Kt_q from motor.Kv
    // (conventions.md: Kt_q = (√3/2)·60/(2π·KV)).
    const config::FirmwareSettings& fw = m.firmware.values;
    l.kt_Nm_A = foc::torque_constant_from_kv_Nm_A(fw.motor_kv_rpm_V);
    foc::ThermalConfig<double> tc;
    tc.resistance_ohm = fw.motor_resistance_ohm;
    tc.thermal_capacity_J_K = fw.motor_thermal_capacity_J_K;
    tc.thermal_resistance_K_W = fw.motor_thermal_resistance_K_W;
    tc.ambient_C = fw.motor_ambient_C;
    tc.derate_temperature_C = c.max_winding_temp_C - kThermalDerateBandC;
    tc.fault_temperature_C = c.max_winding_temp_C;
    tc.ts_s = 1.0 / rate_hz;
    mo.thermal.configure(tc);
  }
  return s;
}

double Supervisor::torque_limit_now_Nm(std::size_t i) const noexcept {
  const Motor& m = motors_[i];
  const MotorLimits& l = m.limits;
  // The q-current limit at the motor, seen at the joint through the gear.
  double lim = std::min(l.torque_limit_Nm, l.kt_Nm_A * l.current_limit_A * l.gear_ratio);
  if (thermal_enabled_) lim *= m.thermal.derate_scale();
  return std::max(lim, 0.0);
}

void Supervisor::fault(FaultReason reason, std::uint8_t motor, std::uint8_t code, std::int64_t now) noexcept {
  if (state_ == SupervisorState::kFault || state_ == SupervisorState::kSafe) return;  // first fault latches
  state_ = SupervisorState::kFault;
  fault_reason_ = reason;
  faulted_motor_ = motor;
  fault_code_ = code;
  fault_time_ns_ = now;
}

void Supervisor::stamp(interfaces::MotorCommands& out, std::uint64_t source_seq,
                       std::int64_t source_time) noexcept {
  out.version = interfaces::MotorCommands::kVersion;
  out.motor_count = static_cast<std::uint32_t>(count_);
  out.source_seq = source_seq;
  out.source_sample_time_ns = source_time;
}

void Supervisor::stop_all(interfaces::MotorCommands& out) noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    interfaces::MotorCommand& c = out.motors[i];
    c = interfaces::MotorCommand{};
    c.id = motors_[i].limits.id;
    c.mode = MotorMode::kStopped;
    c.watchdog_timeout_s = command_timeout_s_;
  }
  for (std::size_t i = count_; i < interfaces::kMaxMotors; ++i) out.motors[i] = interfaces::MotorCommand{};
}

void Supervisor::safe_action(interfaces::MotorCommands& out) noexcept {
  stop_all(out);
  if (safe_action_ != interfaces::SafeAction::kDamp) return;
  for (std::size_t i = 0; i < count_; ++i) {
    interfaces::MotorCommand& c = out.motors[i];
    const Motor& m = motors_[i];
    c.mode = MotorMode::kPosition;
    c.position_rad = m.position_rad;  // irrelevant with kp_scale 0, but finite
    c.velocity_rad_s = 0.0;
    c.kp_scale = 0.0;
    c.kd_scale = damping_kd_scale_;
    c.feedforward_torque_Nm = 0.0;
    c.max_torque_Nm = m.limits.torque_limit_Nm;
  }
}

void Supervisor::check_motors(const interfaces::MotorStates& states, std::int64_t now) noexcept {
  const std::size_t n = std::min<std::size_t>(states.motor_count, interfaces::kMaxMotors);
  bool any_stale = false;
  for (std::size_t i = 0; i < count_; ++i) {
    Motor& m = motors_[i];
    const interfaces::MotorState* s = nullptr;
    if (i < n && states.motors[i].id == m.limits.id) {
      s = &states.motors[i];
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        if (states.motors[k].id == m.limits.id) s = &states.motors[k];
      }
    }
    m.flags &= static_cast<std::uint16_t>(interfaces::kFlagConfigured);
    if (s == nullptr) {
      m.flags |= interfaces::kFlagStale;
      any_stale = true;
      if (state_ == SupervisorState::kRunning) fault(FaultReason::kMotorStale, m.limits.id, 0, now);
      continue;
    }
    m.seen = true;
    m.last_fault = s->fault != 0 ? s->fault : m.last_fault;
    if (s->stale) m.flags |= interfaces::kFlagStale;
    const bool fresh = s->stale == 0;
    if (fresh && finite(s->position_rad)) m.position_rad = s->position_rad;
    // Thermal second opinion from the measured currents (the last good ones while a reply is missing).
    if (thermal_enabled_ && finite(s->q_current_A) && finite(s->d_current_A)) {
      m.thermal.update(s->d_current_A, s->q_current_A);
      if (m.thermal.derate_scale() < 1.0) m.flags |= interfaces::kFlagThermalLimit;
    }
    if (s->fault != 0 && s->fault < kFirstLimitCode) m.flags |= interfaces::kFlagFault;
    if (s->mode == MotorMode::kFault) m.flags |= interfaces::kFlagFault;

    const bool active = state_ == SupervisorState::kRunning || state_ == SupervisorState::kArmed;
    if (!active) continue;
    if ((m.flags & interfaces::kFlagFault) != 0) {
      fault(FaultReason::kMotorFault, m.limits.id, s->fault, now);
      continue;
    }
    if (state_ == SupervisorState::kRunning && s->mode == MotorMode::kPositionTimeout) {
      // The controller's own watchdog fired although we were commanding it: commands are not arriving.
      fault(FaultReason::kMotorFault, m.limits.id, s->fault, now);
      continue;
    }
    if (s->stale) any_stale = true;
    if (s->stale && s->consecutive_missed_replies >= stale_cycles_limit_) {
      // Before running a motor that is not answering yet only holds off arming; while running it is lost.
      if (state_ == SupervisorState::kRunning) fault(FaultReason::kMotorStale, m.limits.id, 0, now);
      continue;
    }
    if (fresh) {
      const double pos = s->position_rad;
      const double vel = s->velocity_rad_s;
      if (!finite(pos) || !finite(vel) || std::abs(vel) > m.limits.velocity_limit_rad_s) {
        m.flags |= interfaces::kFlagVelocityLimit;
        fault(FaultReason::kLimitViolation, m.limits.id, 0, now);
        continue;
      }
      if (pos < m.limits.position_min_rad - kPositionFaultMarginRad ||
          pos > m.limits.position_max_rad + kPositionFaultMarginRad) {
        m.flags |= interfaces::kFlagPositionLimit;
        fault(FaultReason::kLimitViolation, m.limits.id, 0, now);
        continue;
      }
    }
    if (thermal_enabled_ && m.thermal.temperature_C() >= max_winding_temp_C_) {
      fault(FaultReason::kOverTemperature, m.limits.id, 0, now);
    }
  }
  any_stale_ = any_stale;
}

bool Supervisor::on_motor_states(const interfaces::MotorStates& states, std::int64_t now_ns,
                                 interfaces::MotorCommands& out) noexcept {
  if (states.version != interfaces::MotorStates::kVersion) return false;
  if (have_states_ && states.seq <= states_seq_) return false;  // a duplicate or an old sample
  have_states_ = true;
  states_seq_ = states.seq;
  states_sample_ns_ = states.sample_time_ns;
  states_answered_ = false;
  if (state_ == SupervisorState::kBoot)
    state_ = needs_config_ ? SupervisorState::kBoot : SupervisorState::kArmed;
  check_motors(states, now_ns);

  if (state_ == SupervisorState::kRunning) {
    // Heartbeat age in cycles: how many MotorStates have passed since the newest one the controller answered.
    const std::uint64_t age = states_seq_ > controller_source_seq_ ? states_seq_ - controller_source_seq_ : 0;
    if (age > heartbeat_timeout_cycles_ || now_ns - controller_rx_ns_ > heartbeat_timeout_ns_ ||
        !controller_healthy_) {
      fault(FaultReason::kHeartbeatTimeout, 0, 0, now_ns);
    }
  }
  stamp(out, states.seq, states.sample_time_ns);
  switch (state_) {
    case SupervisorState::kRunning:
      return false;  // the controller's answer to this sample carries the commands
    case SupervisorState::kFault:
      safe_action(out);
      state_ = SupervisorState::kSafe;  // latched: the next cycles keep commanding the safe action
      return true;
    case SupervisorState::kSafe:
      if (fault_reason_ == FaultReason::kShutdown) {
        stop_all(out);
      } else {
        safe_action(out);
      }
      return true;
    default:
      stop_all(out);  // boot, configuring, armed: motors stopped (this also clears a watchdog timeout)
      return true;
  }
}

void Supervisor::on_heartbeat(const interfaces::ControllerHeartbeat& hb, std::int64_t now_ns) noexcept {
  if (hb.version != interfaces::ControllerHeartbeat::kVersion) return;
  have_controller_ = true;
  controller_healthy_ = hb.healthy != 0;
  controller_source_seq_ = std::max(controller_source_seq_, hb.source_seq);
  controller_rx_ns_ = now_ns;
}

void Supervisor::vet(const interfaces::JointCommands& cmds, interfaces::MotorCommands& out) noexcept {
  stop_all(out);
  const std::size_t n = std::min<std::size_t>(cmds.joint_count, interfaces::kMaxMotors);
  bool any_limited = false;
  for (std::size_t i = 0; i < count_; ++i) {
    Motor& m = motors_[i];
    const MotorLimits& l = m.limits;
    const interfaces::JointCommand* jc = nullptr;
    for (std::size_t k = 0; k < n; ++k) {
      if (cmds.joints[k].motor_id == l.id) jc = &cmds.joints[k];
    }
    interfaces::MotorCommand& c = out.motors[i];
    if (jc == nullptr || jc->mode == JointCommandMode::kNone) continue;  // stopped
    const bool torque_mode = jc->mode == JointCommandMode::kTorque;
    if (!torque_mode && jc->mode != JointCommandMode::kPosition) continue;
    // Any non-finite number in the request stops that motor: it cannot be vetted.
    if (!finite(jc->feedforward_torque_Nm) || !finite(jc->max_torque_Nm) ||
        (!torque_mode && (!finite(jc->position_rad) || !finite(jc->velocity_rad_s) || !finite(jc->kp_scale) ||
                          !finite(jc->kd_scale)))) {
      continue;
    }
    bool limited = false;
    double tau_lim = torque_limit_now_Nm(i);
    const double deploy_and_current =
        std::min(l.torque_limit_Nm, l.kt_Nm_A * l.current_limit_A * l.gear_ratio);
    if (jc->max_torque_Nm > 0.0) tau_lim = std::min(tau_lim, jc->max_torque_Nm);
    const double tau = std::clamp(jc->feedforward_torque_Nm, -tau_lim, tau_lim);
    if (tau != jc->feedforward_torque_Nm) {
      limited = true;
      m.flags |= interfaces::kFlagTorqueLimited;
      if (l.kt_Nm_A * l.current_limit_A * l.gear_ratio < l.torque_limit_Nm &&
          std::abs(jc->feedforward_torque_Nm) > deploy_and_current) {
        m.flags |= interfaces::kFlagCurrentLimited;
      }
    }
    c.mode = MotorMode::kPosition;
    c.watchdog_timeout_s = command_timeout_s_;
    c.max_torque_Nm = tau_lim;
    c.feedforward_torque_Nm = tau;
    if (torque_mode) {
      c.position_rad = m.position_rad;
      c.velocity_rad_s = 0.0;
      c.kp_scale = 0.0;
      c.kd_scale = 0.0;
    } else {
      const double p = std::clamp(jc->position_rad, l.position_min_rad, l.position_max_rad);
      const double v = std::clamp(jc->velocity_rad_s, -l.velocity_limit_rad_s, l.velocity_limit_rad_s);
      const double kp = std::clamp(jc->kp_scale, 0.0, 1.0);
      const double kd = std::clamp(jc->kd_scale, 0.0, 1.0);
      if (p != jc->position_rad) m.flags |= interfaces::kFlagPositionLimit;
      if (v != jc->velocity_rad_s) m.flags |= interfaces::kFlagVelocityLimit;
      limited = limited || p != jc->position_rad || v != jc->velocity_rad_s || kp != jc->kp_scale ||
                kd != jc->kd_scale;
      c.position_rad = p;
      c.velocity_rad_s = v;
      c.kp_scale = kp;
      c.kd_scale = kd;
    }
    c.limited = limited ? 1 : 0;
    any_limited = any_limited || limited;
  }
  if (any_limited) ++commands_limited_;
}

bool Supervisor::on_joint_commands(const interfaces::JointCommands& cmds, std::int64_t now_ns,
                                   interfaces::MotorCommands& out) noexcept {
  if (cmds.version != interfaces::JointCommands::kVersion) return false;
  if (have_commands_ && cmds.seq <= last_commands_seq_) return false;
  have_commands_ = true;
  last_commands_seq_ = cmds.seq;
  have_controller_ = true;
  controller_source_seq_ = std::max(controller_source_seq_, cmds.source_seq);
  controller_rx_ns_ = now_ns;
  if (!have_states_) return false;
  // Commands computed from states older than the heartbeat allows are not fresh enough to forward.
  if (states_seq_ > cmds.source_seq && states_seq_ - cmds.source_seq > heartbeat_timeout_cycles_)
    return false;
  if (state_ == SupervisorState::kArmed && controller_healthy_ && !any_stale_)
    state_ = SupervisorState::kRunning;
  if (state_ != SupervisorState::kRunning) return false;
  if (states_answered_ && cmds.source_seq <= states_seq_ && cmds.source_seq != states_seq_) return false;
  vet(cmds, out);
  stamp(out, cmds.source_seq, cmds.source_sample_time_ns);
  if (cmds.source_seq == states_seq_) states_answered_ = true;
  return true;
}

bool Supervisor::on_setpoints(const interfaces::JointSetpoints& in,
                              interfaces::JointSetpoints& out) noexcept {
  using interfaces::SetpointField;
  if (in.version != interfaces::JointSetpoints::kVersion || in.joint_count == 0 ||
      in.joint_count > interfaces::kMaxMotors) {
    ++setpoints_rejected_;
    return false;
  }
  // Whole-sample checks first: a setpoint is applied entirely or not at all.
  std::array<bool, interfaces::kMaxMotors> used{};
  std::array<std::size_t, interfaces::kMaxMotors> index{};
  for (std::size_t k = 0; k < in.joint_count; ++k) {
    const interfaces::JointSetpoint& j = in.joints[k];
    std::size_t found = count_;
    for (std::size_t i = 0; i < count_; ++i) {
      if (motors_[i].limits.id == j.motor_id) found = i;
    }
    if (found == count_ || used[found] || !finite(j.position_rad) || !finite(j.velocity_rad_s) ||
        !finite(j.feedforward_torque_Nm)) {
      ++setpoints_rejected_;
      return false;
    }
    used[found] = true;
    index[k] = found;
  }
  out = interfaces::JointSetpoints{};
  out.joint_count = in.joint_count;
  out.source_seq = in.seq;
  out.source_publish_time_ns = in.source_publish_time_ns;
  out.receive_time_ns = in.receive_time_ns;
  bool any = false;
  auto report = [&](std::uint8_t id, SetpointField field, double requested, double applied) {
    any = true;
    last_clamp_motor_ = id;
    last_clamp_field_ = field;
    last_clamp_requested_ = requested;
    last_clamp_applied_ = applied;
  };
  for (std::size_t k = 0; k < in.joint_count; ++k) {
    const interfaces::JointSetpoint& j = in.joints[k];
    Motor& m = motors_[index[k]];
    const MotorLimits& l = m.limits;
    interfaces::JointSetpoint& o = out.joints[k];
    o.motor_id = j.motor_id;
    o.position_rad = std::clamp(j.position_rad, l.position_min_rad, l.position_max_rad);
    o.velocity_rad_s = std::clamp(j.velocity_rad_s, -l.velocity_limit_rad_s, l.velocity_limit_rad_s);
    const double tau_lim = torque_limit_now_Nm(index[k]);
    o.feedforward_torque_Nm = std::clamp(j.feedforward_torque_Nm, -tau_lim, tau_lim);
    if (o.position_rad != j.position_rad) {
      o.clamped |= interfaces::kSetpointClampedPosition;
      report(l.id, SetpointField::kPosition, j.position_rad, o.position_rad);
    }
    if (o.velocity_rad_s != j.velocity_rad_s) {
      o.clamped |= interfaces::kSetpointClampedVelocity;
      report(l.id, SetpointField::kVelocity, j.velocity_rad_s, o.velocity_rad_s);
    }
    if (o.feedforward_torque_Nm != j.feedforward_torque_Nm) {
      o.clamped |= interfaces::kSetpointClampedTorque;
      report(l.id, SetpointField::kFeedforwardTorque, j.feedforward_torque_Nm, o.feedforward_torque_Nm);
    }
    m.setpoint_clamped = o.clamped != 0;
  }
  ++setpoints_vetted_;
  if (any) ++setpoints_clamped_;
  return true;
}

bool Supervisor::on_states_timeout(std::int64_t now_ns, interfaces::MotorCommands& out) noexcept {
  if (state_ == SupervisorState::kRunning || state_ == SupervisorState::kArmed) {
    for (std::size_t i = 0; i < count_; ++i) motors_[i].flags |= interfaces::kFlagStale;
    fault(FaultReason::kMotorStale, 0, 0, now_ns);
  }
  if (state_ == SupervisorState::kFault) state_ = SupervisorState::kSafe;
  if (state_ != SupervisorState::kSafe) return false;
  stamp(out, states_seq_, states_sample_ns_);
  safe_action(out);
  return true;
}

void Supervisor::shutdown(std::int64_t now_ns, interfaces::MotorCommands& out) noexcept {
  if (state_ != SupervisorState::kFault && state_ != SupervisorState::kSafe) {
    fault_reason_ = FaultReason::kShutdown;
    fault_time_ns_ = now_ns;
  }
  state_ = SupervisorState::kSafe;
  stamp(out, states_seq_, states_sample_ns_);
  stop_all(out);
}

void Supervisor::begin_configuring() noexcept {
  if (state_ == SupervisorState::kBoot) state_ = SupervisorState::kConfiguring;
}

void Supervisor::configuration_finished(bool ok, std::uint8_t failed_motor, std::int64_t now_ns) noexcept {
  if (state_ != SupervisorState::kConfiguring && state_ != SupervisorState::kBoot) return;
  if (ok) {
    for (std::size_t i = 0; i < count_; ++i) motors_[i].flags |= interfaces::kFlagConfigured;
    state_ = SupervisorState::kArmed;
    return;
  }
  state_ = SupervisorState::kArmed;  // so that fault() latches from an active state
  fault(FaultReason::kConfigFailed, failed_motor, 0, now_ns);
}

void Supervisor::fill_status(interfaces::SupervisorStatus& s, std::int64_t now_ns) const noexcept {
  s.version = interfaces::SupervisorStatus::kVersion;
  s.motor_count = static_cast<std::uint32_t>(count_);
  s.state = state_;
  s.safe_action = safe_action_;
  s.fault_reason = fault_reason_;
  s.faulted_motor_id = faulted_motor_;
  s.fault_code = fault_code_;
  s.fault_time_ns = fault_time_ns_;
  s.last_heartbeat_age_ns = have_controller_ ? now_ns - controller_rx_ns_ : -1;
  s.commands_limited = commands_limited_;
  s.setpoints_vetted = setpoints_vetted_;
  s.setpoints_clamped = setpoints_clamped_;
  s.setpoints_rejected = setpoints_rejected_;
  s.last_setpoint_clamp_motor_id = last_clamp_motor_;
  s.last_setpoint_clamp_field = last_clamp_field_;
  s.last_setpoint_clamp_requested = last_clamp_requested_;
  s.last_setpoint_clamp_applied = last_clamp_applied_;
  for (std::size_t i = 0; i < interfaces::kMaxMotors; ++i) {
    s.motors[i] = interfaces::SupervisorMotorStatus{};
    if (i >= count_) continue;
    s.motors[i].id = motors_[i].limits.id;
    s.motors[i].fault = motors_[i].last_fault;
    s.motors[i].flags = static_cast<std::uint16_t>(
        motors_[i].flags | (motors_[i].setpoint_clamped ? interfaces::kFlagSetpointClamped : 0u));
    s.motors[i].estimated_winding_temp_C = motors_[i].thermal.temperature_C();
  }
}

}  // namespace focrt::robot
