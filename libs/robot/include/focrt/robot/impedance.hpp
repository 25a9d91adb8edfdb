// The controller of focrt-impedance: turns one MotorStates sample into one JointCommands sample.
//   joint:     τ = Kp(θref − θ) + Kd(ωref − ω) + τff per joint, θref a constant or a sine;
//   cartesian: F = K(xref − x) + D(ẋref − ẋ), τ = JᵀF + G(q) for the two-link leg (leg.hpp), xref a hold
//              point or a circle.
// Output either torque commands, or moteus position-mode commands whose kp_scale/kd_scale reproduce the same
// stiffness and damping with the firmware's servo.pid_position.kp/kd (controller.output).
//
// Reference time: trajectories are functions of CLOCK_MONOTONIC time (phase ω·t), evaluated at the states'
// sample_time_ns, so any process on the host (the demo, the tests) computes the same reference for a given
// sample without a message carrying it. A Cartesian controller starts with a joint-space move (minimum jerk,
// kStartupMoveS) from wherever the leg is to the inverse kinematics of the reference at the end of the move,
// so it never starts in (or stays stuck at) the straight-leg singularity.
//
// Setpoints (only when the deployment sets telemetry.setpoints_enabled): vetted JointSetpoints (the
// supervisor's JointSetpoints.vetted, already clamped into the limits) become the joint-space reference
// (θref, ωref, τff) from the first sample on, replacing the deployment's trajectory for good:
//   joint:     τ = Kp(θref − θ) + Kd(ωref − ω) + τff with the deployment's kp/kd;
//   cartesian: the foot trajectory (and the start-up move) is suspended; the leg is held in joint space,
//              τ = Kq(qref − q) + Dq(q̇ref − q̇) + G(q) + τff with Kq = JᵀKJ, Dq = JᵀDJ fixed at the
//              trajectory centre's posture (so a straight-leg setpoint keeps a stiffness), gravity
//              compensated as before. Position output sends qref/q̇ref with the diagonal of Kq/Dq.
// A sample sets the joints it names; the others keep their reference (on the first sample: the position
// they are at, zero velocity and feed-forward). A setpoint older than telemetry.setpoint_timeout_s (counted
// from when focrt-telemetry received it) is held: θref stays, ωref = τff = 0. The controller never returns
// to the trajectory by itself (that would jump); a restart does.
//
// create() validates and allocates (not RT); update() and on_setpoints() are RT: fixed-size, no
// allocation, no syscalls. It must never emit a command for a motor that is missing from the states, nor a
// non-finite value.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/robot/leg.hpp"
#include "focrt/rt/status.hpp"

namespace focrt::robot {

inline constexpr double kStartupMoveS = 1.0;

struct FootReference {
  Vec2 position_m = Vec2::Zero();
  Vec2 velocity_m_s = Vec2::Zero();
  Vec2 acceleration_m_s2 = Vec2::Zero();
};

// The foot trajectory of a Cartesian deployment at monotonic time t (seconds).
FootReference foot_reference(const config::FootTrajectory& trajectory, double t_s);

struct JointReference {
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double feedforward_torque_Nm = 0.0;
};
// The joint set-point of a joint-space deployment at monotonic time t (seconds).
JointReference joint_reference(const config::JointTarget& target, double t_s);

// Minimum-jerk blend s(u) = 10u³ − 15u⁴ + 6u⁵ on u ∈ [0, 1] and its derivative ds/du.
double min_jerk(double u);
double min_jerk_rate(double u);

// The leg model the controller uses (deployment controller.cartesian).
LegModel controller_leg_model(const config::Deployment& d);

class ImpedanceController {
 public:
  static rt::Result<ImpedanceController> create(const config::Deployment& d);

  // RT: one cycle. `out` is filled completely (seq is left to the caller).
  void update(const interfaces::MotorStates& states, interfaces::JointCommands& out) noexcept;
  // RT: a vetted setpoint sample. Ignored when setpoints are disabled, and entries for unknown motors or
  // with non-finite values are ignored (the supervisor already rejects them; this is the last line).
  void on_setpoints(const interfaces::JointSetpoints& setpoints) noexcept;

  bool setpoints_enabled() const { return setpoints_enabled_; }
  bool setpoint_mode() const { return setpoint_mode_; }
  // The reference of joint i in setpoint mode (tests, diagnostics).
  const JointReference& setpoint_reference(std::size_t i) const { return joints_[i].setpoint; }
  std::uint64_t setpoints_applied() const { return setpoints_applied_; }
  std::uint64_t setpoint_timeouts() const { return setpoint_timeouts_; }
  // Cartesian setpoint mode's joint stiffness and damping (JᵀKJ, JᵀDJ at the trajectory centre).
  const Mat2& setpoint_stiffness() const { return setpoint_kq_; }
  const Mat2& setpoint_damping() const { return setpoint_dq_; }

  std::size_t joint_count() const { return count_; }
  bool cartesian() const { return type_ == config::ControllerType::kCartesian; }
  // Last computed Cartesian values (RT readable; for LoopStats / tests).
  const Vec2& last_foot_position() const { return last_foot_; }
  const Vec2& last_foot_reference() const { return last_foot_ref_; }
  bool started() const { return started_; }
  std::uint64_t missing_motor_cycles() const { return missing_motor_cycles_; }

 private:
  struct Joint {
    std::uint8_t motor_id = 0;
    double torque_limit_Nm = 0.0;
    config::JointTarget target;
    double kp_fw_joint_Nm_rad = 0.0;   // firmware position kp seen at the joint
    double kd_fw_joint_Nms_rad = 0.0;  // firmware position kd seen at the joint
    JointReference setpoint;           // setpoint mode: the reference
    std::int64_t setpoint_receive_ns = 0;
    bool has_setpoint = false;  // a setpoint named this joint (else: hold where it was)
  };

  void update_setpoint_mode(const std::array<double, interfaces::kMaxMotors>& pos,
                            const std::array<double, interfaces::kMaxMotors>& vel, const Vec2& q,
                            const Vec2& qd, std::int64_t sample_time_ns,
                            interfaces::JointCommands& out) noexcept;

  bool read_joints(const interfaces::MotorStates& states, Vec2* q, Vec2* qd,
                   std::array<double, interfaces::kMaxMotors>* pos,
                   std::array<double, interfaces::kMaxMotors>* vel) noexcept;
  void emit(std::size_t i, double pos_ref, double vel_ref, double kp, double kd, double tau_ff, double pos,
            double vel, interfaces::JointCommand& c) const noexcept;

  config::ControllerType type_ = config::ControllerType::kJoint;
  config::CommandOutput output_ = config::CommandOutput::kTorque;
  double kp_Nm_rad_ = 0.0;
  double kd_Nms_rad_ = 0.0;
  config::CartesianControllerConfig cart_{};
  LegModel leg_{};
  Mat2 stiffness_ = Mat2::Zero();
  Mat2 damping_ = Mat2::Zero();
  std::array<Joint, interfaces::kMaxMotors> joints_{};
  std::size_t count_ = 0;

  bool started_ = false;
  double start_t_s_ = 0.0;
  Vec2 q_start_ = Vec2::Zero();
  Vec2 q_goal_ = Vec2::Zero();
  Vec2 last_foot_ = Vec2::Zero();
  Vec2 last_foot_ref_ = Vec2::Zero();
  std::uint64_t missing_motor_cycles_ = 0;

  bool setpoints_enabled_ = false;
  std::int64_t setpoint_timeout_ns_ = 200'000'000;
  bool setpoint_mode_ = false;
  bool setpoint_hold_initialised_ = false;  // joints no setpoint named hold the position of entry
  Mat2 setpoint_kq_ = Mat2::Zero();
  Mat2 setpoint_dq_ = Mat2::Zero();
  std::uint64_t setpoints_applied_ = 0;
  std::uint64_t setpoint_timeouts_ = 0;  // cycles on which a joint's setpoint was held for age
};

}  // namespace focrt::robot
