#include "focrt/robot/impedance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace focrt::robot {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double clamp_abs(double v, double limit) {
  return std::clamp(v, -limit, limit);
}

}  // namespace

double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

double min_jerk_rate(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return 30.0 * u * u * (1.0 - u) * (1.0 - u);
}

FootReference foot_reference(const config::FootTrajectory& tr, double t_s) {
  FootReference r;
  const Vec2 c(tr.center_m[0], tr.center_m[1]);
  if (tr.type == config::FootTrajectoryType::kHold || tr.radius_m == 0.0) {
    r.position_m = c;
    return r;
  }
  const double w = kTwoPi / tr.period_s;
  // Phase reduced modulo one revolution first: ω·t with t ~ 1e5 s would lose digits of the angle.
  const double phase = w * std::fmod(t_s, tr.period_s);
  const double cs = std::cos(phase), sn = std::sin(phase);
  r.position_m = c + tr.radius_m * Vec2(cs, sn);
  r.velocity_m_s = tr.radius_m * w * Vec2(-sn, cs);
  r.acceleration_m_s2 = -tr.radius_m * w * w * Vec2(cs, sn);
  return r;
}

JointReference joint_reference(const config::JointTarget& t, double t_s) {
  JointReference r;
  r.position_rad = t.position_rad;
  r.velocity_rad_s = t.velocity_rad_s;
  r.feedforward_torque_Nm = t.feedforward_torque_Nm;
  if (t.amplitude_rad > 0.0) {
    const double w = kTwoPi / t.period_s;
    const double phase = w * std::fmod(t_s, t.period_s);
    r.position_rad += t.amplitude_rad * std::sin(phase);
    r.velocity_rad_s += t.amplitude_rad * w * std::cos(phase);
  }
  return r;
}

LegModel controller_leg_model(const config::Deployment& d) {
  LegModel m;
  m.link_lengths_m = d.controller.cartesian.link_lengths_m;
  m.link_masses_kg = d.controller.cartesian.link_masses_kg;
  // The controller's model uses the simulated gravity when there is one, standard gravity otherwise.
  m.gravity_m_s2 = d.simulation.load == config::LoadType::kLeg ? d.simulation.leg.gravity_m_s2 : 9.81;
  return m;
}

rt::Result<ImpedanceController> ImpedanceController::create(const config::Deployment& d) {
  using R = rt::Result<ImpedanceController>;
  ImpedanceController c;
  c.type_ = d.controller.type;
  c.output_ = d.controller.output;
  c.kp_Nm_rad_ = d.controller.joint.kp_Nm_rad;
  c.kd_Nms_rad_ = d.controller.joint.kd_Nms_rad;
  c.cart_ = d.controller.cartesian;
  c.leg_ = controller_leg_model(d);
  c.stiffness_ = Vec2(c.cart_.stiffness_N_m[0], c.cart_.stiffness_N_m[1]).asDiagonal();
  c.damping_ = Vec2(c.cart_.damping_Ns_m[0], c.cart_.damping_Ns_m[1]).asDiagonal();
  if (d.motors.size() > interfaces::kMaxMotors) return R::failure("too many motors");
  if (c.type_ == config::ControllerType::kCartesian && d.motors.size() != 2) {
    return R::failure(d.source_file + ": controller.type: cartesian needs exactly two motors (hip, knee)");
  }
  for (const auto& t : d.controller.joint.targets) {
    bool found = false;
    for (const auto& m : d.motors) found = found || m.joint == t.joint;
    if (!found) {
      return R::failure(d.source_file + ": controller.joint.targets: joint '" + t.joint +
                        "' is not a motors[].joint");
    }
  }
  c.setpoints_enabled_ = d.telemetry.setpoints_enabled;
  c.setpoint_timeout_ns_ = static_cast<std::int64_t>(d.telemetry.setpoint_timeout_s * 1e9);
  if (c.setpoints_enabled_ && c.type_ == config::ControllerType::kCartesian) {
    // Setpoint-mode gains: the Cartesian impedance mapped to the joints at the trajectory centre's posture,
    // once, so they do not depend on where a setpoint puts the leg (JᵀKJ is singular with the leg straight).
    const Vec2 centre(c.cart_.trajectory.center_m[0], c.cart_.trajectory.center_m[1]);
    const auto q0 = leg_inverse_kinematics(c.leg_, centre, true);
    if (!q0) {
      return R::failure(d.source_file +
                        ": controller.cartesian.trajectory.center_m is out of the leg's reach: setpoint mode "
                        "takes its joint stiffness there");
    }
    const Mat2 j0 = leg_jacobian(c.leg_, *q0);
    c.setpoint_kq_ = j0.transpose() * c.stiffness_ * j0;
    c.setpoint_dq_ = j0.transpose() * c.damping_ * j0;
  }
  c.count_ = d.motors.size();
  for (std::size_t i = 0; i < d.motors.size(); ++i) {
    const config::MotorConfig& m = d.motors[i];
    Joint& j = c.joints_[i];
    j.motor_id = static_cast<std::uint8_t>(m.id);
    // MotorStates and JointCommands are both in joint units (the transport converts at the bus:
    // libs/transport/units.hpp), so values pass as they are; the gear only enters the firmware gains below.
    j.torque_limit_Nm = m.torque_limit_Nm;
    j.target = config::JointTarget{};
    j.target.joint = m.joint;
    for (const auto& t : d.controller.joint.targets) {
      if (t.joint == m.joint) j.target = t;
    }
    // The firmware's position gains as the deployment sets them (the firmware's defaults otherwise).
    // servo.pid_position.kp is N·m per motor revolution: per radian at the motor it is kp/2π, and a motor
    // stiffness k appears at the joint as gear²·k.
    const double kp_rev = m.firmware.values.pid_position_kp_Nm_rev;
    const double kd_rev = m.firmware.values.pid_position_kd_Nm_s_rev;
    const double g2 = m.gear_ratio * m.gear_ratio;
    j.kp_fw_joint_Nm_rad = g2 * kp_rev / kTwoPi;
    j.kd_fw_joint_Nms_rad = g2 * kd_rev / kTwoPi;
    if (c.output_ == config::CommandOutput::kPosition &&
        !(j.kp_fw_joint_Nm_rad > 0.0 && j.kd_fw_joint_Nms_rad > 0.0)) {
      return R::failure(d.source_file + ": motors[" + std::to_string(i) +
                        "].firmware: controller.output position needs servo.pid_position.kp and .kd > 0");
    }
  }
  return c;
}

bool ImpedanceController::read_joints(const interfaces::MotorStates& states, Vec2* q, Vec2* qd,
                                      std::array<double, interfaces::kMaxMotors>* pos,
                                      std::array<double, interfaces::kMaxMotors>* vel) noexcept {
  const std::size_t n = std::min<std::size_t>(states.motor_count, interfaces::kMaxMotors);
  for (std::size_t i = 0; i < count_; ++i) {
    const interfaces::MotorState* s = nullptr;
    // Usually the transport keeps the deployment's order; look the id up when it does not.
    if (i < n && states.motors[i].id == joints_[i].motor_id) {
      s = &states.motors[i];
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        if (states.motors[k].id == joints_[i].motor_id) s = &states.motors[k];
      }
    }
    if (s == nullptr || !std::isfinite(s->position_rad) || !std::isfinite(s->velocity_rad_s)) return false;
    (*pos)[i] = s->position_rad;
    (*vel)[i] = s->velocity_rad_s;
  }
  if (count_ >= 2) {
    *q = Vec2((*pos)[0], (*pos)[1]);
    *qd = Vec2((*vel)[0], (*vel)[1]);
  }
  return true;
}

void ImpedanceController::emit(std::size_t i, double pos_ref, double vel_ref, double kp, double kd,
                               double tau_ff, double pos, double vel,
                               interfaces::JointCommand& c) const noexcept {
  const Joint& j = joints_[i];
  c = interfaces::JointCommand{};
  c.motor_id = j.motor_id;
  c.max_torque_Nm = j.torque_limit_Nm;
  if (output_ == config::CommandOutput::kTorque) {
    c.mode = interfaces::JointCommandMode::kTorque;
    c.position_rad = pos;
    c.velocity_rad_s = vel;
    c.feedforward_torque_Nm =
        clamp_abs(kp * (pos_ref - pos) + kd * (vel_ref - vel) + tau_ff, j.torque_limit_Nm);
  } else {
    c.mode = interfaces::JointCommandMode::kPosition;
    c.position_rad = pos_ref;
    c.velocity_rad_s = vel_ref;
    c.feedforward_torque_Nm = clamp_abs(tau_ff, j.torque_limit_Nm);
    c.kp_scale = kp / j.kp_fw_joint_Nm_rad;
    c.kd_scale = kd / j.kd_fw_joint_Nms_rad;
  }
}

void ImpedanceController::update(const interfaces::MotorStates& states,
                                 interfaces::JointCommands& out) noexcept {
  out.joint_count = static_cast<std::uint32_t>(count_);
  out.source_seq = states.seq;
  out.source_sample_time_ns = states.sample_time_ns;
  std::array<double, interfaces::kMaxMotors> pos{}, vel{};
  Vec2 q = Vec2::Zero(), qd = Vec2::Zero();
  if (!read_joints(states, &q, &qd, &pos, &vel)) {
    // A motor is missing from the states: command nothing (kNone) rather than act on a partial picture.
    ++missing_motor_cycles_;
    for (std::size_t i = 0; i < count_; ++i) {
      out.joints[i] = interfaces::JointCommand{};
      out.joints[i].motor_id = joints_[i].motor_id;
    }
    return;
  }
  const double t_s = static_cast<double>(states.sample_time_ns) * 1e-9;

  if (setpoint_mode_) {
    update_setpoint_mode(pos, vel, q, qd, states.sample_time_ns, out);
    return;
  }

  if (type_ == config::ControllerType::kJoint) {
    for (std::size_t i = 0; i < count_; ++i) {
      const JointReference r = joint_reference(joints_[i].target, t_s);
      emit(i, r.position_rad, r.velocity_rad_s, kp_Nm_rad_, kd_Nms_rad_, r.feedforward_torque_Nm, pos[i],
           vel[i], out.joints[i]);
    }
    return;
  }

  // Cartesian leg.
  const Vec2 g = cart_.gravity_compensation ? leg_gravity_torque(leg_, q) : Vec2::Zero();
  last_foot_ = leg_foot_position(leg_, q);
  if (!started_) {
    started_ = true;
    start_t_s_ = t_s;
    q_start_ = q;
    const FootReference goal = foot_reference(cart_.trajectory, t_s + kStartupMoveS);
    const auto ik = leg_inverse_kinematics(leg_, goal.position_m, true);
    // Out of reach (a misconfigured trajectory): hold where the leg is.
    q_goal_ = ik ? *ik : q;
  }
  const double since_start = t_s - start_t_s_;
  if (since_start < kStartupMoveS) {
    // Joint-space move with the Cartesian impedance mapped to the joints at the goal: Kq = JᵀKJ, Dq = JᵀDJ.
    const Mat2 jg = leg_jacobian(leg_, q_goal_);
    const Mat2 kq = jg.transpose() * stiffness_ * jg;
    const Mat2 dq = jg.transpose() * damping_ * jg;
    const double u = since_start / kStartupMoveS;
    const Vec2 q_ref = q_start_ + (q_goal_ - q_start_) * min_jerk(u);
    const Vec2 qd_ref = (q_goal_ - q_start_) * (min_jerk_rate(u) / kStartupMoveS);
    last_foot_ref_ = leg_foot_position(leg_, q_ref);
    if (output_ == config::CommandOutput::kTorque) {
      const Vec2 tau = kq * (q_ref - q) + dq * (qd_ref - qd) + g;
      for (std::size_t i = 0; i < 2; ++i) emit(i, 0.0, 0.0, 0.0, 0.0, tau(i), pos[i], vel[i], out.joints[i]);
    } else {
      for (std::size_t i = 0; i < 2; ++i) {
        emit(i, q_ref(i), qd_ref(i), kq(i, i), dq(i, i), g(i), pos[i], vel[i], out.joints[i]);
      }
    }
    return;
  }

  const FootReference ref = foot_reference(cart_.trajectory, t_s);
  last_foot_ref_ = ref.position_m;
  const Mat2 j = leg_jacobian(leg_, q);
  if (output_ == config::CommandOutput::kTorque) {
    const Vec2 f = stiffness_ * (ref.position_m - last_foot_) + damping_ * (ref.velocity_m_s - j * qd);
    const Vec2 tau = j.transpose() * f + g;
    for (std::size_t i = 0; i < 2; ++i) emit(i, 0.0, 0.0, 0.0, 0.0, tau(i), pos[i], vel[i], out.joints[i]);
    return;
  }
  // Position output: the firmware closes the joint loop around q_ref = IK(xref), q̇ref = J⁻¹ẋref, with the
  // joint stiffness JᵀKJ (diagonal part: the firmware's loops are per joint) and gravity as feed-forward.
  const auto q_ref = leg_inverse_kinematics(leg_, ref.position_m, true);
  const Vec2 qr = q_ref ? *q_ref : q;
  const Mat2 jr = leg_jacobian(leg_, qr);
  const double det = jr.determinant();
  const Vec2 qd_ref = std::abs(det) > 1e-9 ? Vec2(jr.inverse() * ref.velocity_m_s) : Vec2::Zero();
  const Mat2 kq = jr.transpose() * stiffness_ * jr;
  const Mat2 dq = jr.transpose() * damping_ * jr;
  for (std::size_t i = 0; i < 2; ++i)
    emit(i, qr(i), qd_ref(i), kq(i, i), dq(i, i), g(i), pos[i], vel[i], out.joints[i]);
}

void ImpedanceController::on_setpoints(const interfaces::JointSetpoints& sp) noexcept {
  if (!setpoints_enabled_ || sp.version != interfaces::JointSetpoints::kVersion) return;
  const std::size_t n = std::min<std::size_t>(sp.joint_count, interfaces::kMaxMotors);
  bool applied = false;
  for (std::size_t k = 0; k < n; ++k) {
    const interfaces::JointSetpoint& e = sp.joints[k];
    if (!std::isfinite(e.position_rad) || !std::isfinite(e.velocity_rad_s) ||
        !std::isfinite(e.feedforward_torque_Nm)) {
      continue;
    }
    for (std::size_t i = 0; i < count_; ++i) {
      Joint& j = joints_[i];
      if (j.motor_id != e.motor_id) continue;
      j.setpoint.position_rad = e.position_rad;
      j.setpoint.velocity_rad_s = e.velocity_rad_s;
      j.setpoint.feedforward_torque_Nm = e.feedforward_torque_Nm;
      j.setpoint_receive_ns = sp.receive_time_ns;
      j.has_setpoint = true;
      applied = true;
    }
  }
  if (!applied) return;
  ++setpoints_applied_;
  setpoint_mode_ = true;
}

void ImpedanceController::update_setpoint_mode(const std::array<double, interfaces::kMaxMotors>& pos,
                                               const std::array<double, interfaces::kMaxMotors>& vel,
                                               const Vec2& q, const Vec2& qd, std::int64_t sample_time_ns,
                                               interfaces::JointCommands& out) noexcept {
  if (!setpoint_hold_initialised_) {
    // Joints no setpoint has named yet hold the position they are at when setpoint mode begins.
    setpoint_hold_initialised_ = true;
    for (std::size_t i = 0; i < count_; ++i) {
      Joint& j = joints_[i];
      if (j.has_setpoint) continue;
      j.setpoint = JointReference{pos[i], 0.0, 0.0};
    }
  }
  // The reference each joint uses this cycle: a setpoint older than the timeout is held (position only).
  std::array<JointReference, interfaces::kMaxMotors> ref{};
  for (std::size_t i = 0; i < count_; ++i) {
    Joint& j = joints_[i];
    ref[i] = j.setpoint;
    if (j.has_setpoint && sample_time_ns - j.setpoint_receive_ns > setpoint_timeout_ns_) {
      ref[i].velocity_rad_s = 0.0;
      ref[i].feedforward_torque_Nm = 0.0;
      ++setpoint_timeouts_;
    }
  }
  if (type_ == config::ControllerType::kJoint) {
    for (std::size_t i = 0; i < count_; ++i) {
      emit(i, ref[i].position_rad, ref[i].velocity_rad_s, kp_Nm_rad_, kd_Nms_rad_,
           ref[i].feedforward_torque_Nm, pos[i], vel[i], out.joints[i]);
    }
    return;
  }
  // Cartesian leg held in joint space: Kq, Dq fixed at the trajectory centre, gravity compensated.
  const Vec2 g = cart_.gravity_compensation ? leg_gravity_torque(leg_, q) : Vec2::Zero();
  last_foot_ = leg_foot_position(leg_, q);
  const Vec2 q_ref(ref[0].position_rad, ref[1].position_rad);
  const Vec2 qd_ref(ref[0].velocity_rad_s, ref[1].velocity_rad_s);
  const Vec2 tau_ff(ref[0].feedforward_torque_Nm, ref[1].feedforward_torque_Nm);
  last_foot_ref_ = leg_foot_position(leg_, q_ref);
  if (output_ == config::CommandOutput::kTorque) {
    const Vec2 tau = setpoint_kq_ * (q_ref - q) + setpoint_dq_ * (qd_ref - qd) + g + tau_ff;
    for (std::size_t i = 0; i < 2; ++i) emit(i, 0.0, 0.0, 0.0, 0.0, tau(i), pos[i], vel[i], out.joints[i]);
    return;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    emit(i, q_ref(i), qd_ref(i), setpoint_kq_(i, i), setpoint_dq_(i, i), g(i) + tau_ff(i), pos[i], vel[i],
         out.joints[i]);
  }
}

}  // namespace focrt::robot
