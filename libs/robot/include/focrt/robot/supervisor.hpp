// The safety logic of focrt-supervisor, the only source of MotorCommands. State machine
//   boot → configuring (push each motor's firmware keys, read them back) → armed → running → fault → safe
// and, every cycle, the vetting of the controller's JointCommands (joint units, like MotorStates and
// MotorCommands: the transport converts at the bus): torque limit (deployment torque_limit_Nm, the q-current
// limit through the torque constant, the host thermal model's derating), position clamp into [min, max],
// velocity clamp, gain scales clamped to [0, 1] (the firmware's configured gains are the stiffest the
// supervisor lets through), and the firmware watchdog timeout on every command. It reacts to a motor fault (→
// safe, naming the motor and its code), a stale motor, a measured velocity or position outside its hard
// limit, the thermal model, and a missing or late controller (heartbeat age counted in cycles of
// MotorStates), by commanding the configured safe action: stop (freewheel, mode 0) or damp (position mode,
// kp_scale 0, kd_scale = damping_kd_scale). Faults latch until restart. Nothing reaches a motor that this
// class has not checked; every output is finite.
//
// Setpoints (only when the deployment enables them): the raw JointSetpoints focrt-telemetry forwards from
// DDS are vetted here before the controller may use them — position clamped into [min, max], velocity to
// ±velocity_limit_rad_s, feed-forward torque to the torque limit now — and republished as
// JointSetpoints.vetted, the only setpoint topic the controller reads. Every clamp is reported (counters,
// the last clamped motor, field, requested and applied value, a per-motor flag in SupervisorStatus); a
// sample naming an unknown or repeated motor, or carrying a non-finite value, is rejected whole. The
// controller's resulting JointCommands are then vetted like any others.
//
// create() is not RT (strings); on_* and fill_status are RT: no allocation, no syscalls, fixed arrays. The
// configuration push that precedes arming is ConfigPush (config_push.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "focrt/config/deployment.hpp"
#include "focrt/foc/thermal.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/rt/status.hpp"

namespace focrt::robot {

// Moteus fault codes from 96 up are limits the controller is enforcing while it keeps running.
inline constexpr std::uint8_t kFirstLimitCode = 96;
// A measured joint position this far outside [min, max] is a hard-limit fault (commands are clamped inside).
inline constexpr double kPositionFaultMarginRad = 0.1;
// The thermal model derates the torque limit linearly over this band below max_winding_temp_C.
inline constexpr double kThermalDerateBandC = 10.0;

class Supervisor {
 public:
  struct MotorLimits {
    std::uint8_t id = 0;
    double gear_ratio = 1.0;        // motor turns per joint turn: the q-current limit seen at the joint
    double position_min_rad = 0.0;  // joint
    double position_max_rad = 0.0;
    double velocity_limit_rad_s = 0.0;
    double torque_limit_Nm = 0.0;  // joint
    double current_limit_A = 0.0;
    double kt_Nm_A = 0.0;  // motor torque constant on i_q
  };

  // rate_hz: the MotorStates rate (heartbeat timeout in cycles, thermal model step).
  static rt::Result<Supervisor> create(const config::Deployment& d, double rate_hz);

  // RT: a new MotorStates sample. Returns true when `out` holds commands to publish now: the stop command
  // before running, the safe action after a fault (including one this sample revealed). While running and
  // healthy it returns false: the commands follow when the controller answers this sample.
  bool on_motor_states(const interfaces::MotorStates& states, std::int64_t now_ns,
                       interfaces::MotorCommands& out) noexcept;
  // RT: new controller commands. Returns true when `out` holds vetted commands to publish.
  bool on_joint_commands(const interfaces::JointCommands& cmds, std::int64_t now_ns,
                         interfaces::MotorCommands& out) noexcept;
  // RT: the controller's heartbeat (alive even when it has nothing new to command).
  void on_heartbeat(const interfaces::ControllerHeartbeat& hb, std::int64_t now_ns) noexcept;
  // RT: no MotorStates within the loop's deadline (transport gone): every motor counts as stale.
  bool on_states_timeout(std::int64_t now_ns, interfaces::MotorCommands& out) noexcept;
  // RT: a raw setpoint sample (focrt-telemetry's JointSetpoints). Returns true when `out` holds the vetted
  // copy to publish on JointSetpoints.vetted (seq and publish_time_ns left to the caller); false when the
  // sample is rejected (counted in setpoints_rejected).
  bool on_setpoints(const interfaces::JointSetpoints& in, interfaces::JointSetpoints& out) noexcept;
  // RT: SIGTERM: stop every motor, latch safe with reason shutdown.
  void shutdown(std::int64_t now_ns, interfaces::MotorCommands& out) noexcept;

  // Configuration hand-off (ConfigPush calls these around its push over the diagnostic channel).
  void begin_configuring() noexcept;
  void configuration_finished(bool ok, std::uint8_t failed_motor, std::int64_t now_ns) noexcept;

  void fill_status(interfaces::SupervisorStatus& s, std::int64_t now_ns) const noexcept;

  interfaces::SupervisorState state() const { return state_; }
  interfaces::FaultReason fault_reason() const { return fault_reason_; }
  std::uint8_t faulted_motor_id() const { return faulted_motor_; }
  std::uint8_t fault_code() const { return fault_code_; }
  std::uint32_t heartbeat_timeout_cycles() const { return heartbeat_timeout_cycles_; }
  std::size_t motor_count() const { return count_; }
  const MotorLimits& limits(std::size_t i) const { return motors_[i].limits; }
  double thermal_estimate_C(std::size_t i) const { return motors_[i].thermal.temperature_C(); }
  // Effective joint torque limit now (deployment, current and thermal limits).
  double torque_limit_now_Nm(std::size_t i) const noexcept;
  bool needs_configuration() const { return needs_config_; }

 private:
  struct Motor {
    MotorLimits limits;
    foc::ThermalModel<double> thermal;
    std::uint8_t last_fault = 0;
    std::uint16_t flags = 0;
    double position_rad = 0.0;  // last measured, motor side
    bool seen = false;
    bool setpoint_clamped = false;  // the newest vetted setpoint for this motor was clamped
  };

  void fault(interfaces::FaultReason reason, std::uint8_t motor, std::uint8_t code,
             std::int64_t now) noexcept;
  void safe_action(interfaces::MotorCommands& out) noexcept;
  void stop_all(interfaces::MotorCommands& out) noexcept;
  void stamp(interfaces::MotorCommands& out, std::uint64_t source_seq, std::int64_t source_time) noexcept;
  void check_motors(const interfaces::MotorStates& states, std::int64_t now) noexcept;
  void vet(const interfaces::JointCommands& cmds, interfaces::MotorCommands& out) noexcept;

  std::array<Motor, interfaces::kMaxMotors> motors_{};
  std::size_t count_ = 0;
  interfaces::SafeAction safe_action_ = interfaces::SafeAction::kStop;
  double damping_kd_scale_ = 1.0;
  double command_timeout_s_ = 0.05;
  double max_winding_temp_C_ = 90.0;
  bool thermal_enabled_ = true;
  std::uint32_t stale_cycles_limit_ = 3;
  std::uint32_t heartbeat_timeout_cycles_ = 10;
  std::int64_t heartbeat_timeout_ns_ = 10'000'000;
  bool needs_config_ = false;

  interfaces::SupervisorState state_ = interfaces::SupervisorState::kBoot;
  interfaces::FaultReason fault_reason_ = interfaces::FaultReason::kNone;
  std::uint8_t faulted_motor_ = 0;
  std::uint8_t fault_code_ = 0;
  std::int64_t fault_time_ns_ = 0;

  bool have_states_ = false;
  bool any_stale_ = true;         // a motor was stale or missing in the newest states
  std::uint64_t states_seq_ = 0;  // newest MotorStates answered
  std::int64_t states_sample_ns_ = 0;
  bool states_answered_ = false;  // vetted commands already published for states_seq_
  bool have_controller_ = false;
  bool controller_healthy_ = true;
  std::uint64_t controller_source_seq_ = 0;  // newest MotorStates.seq the controller has answered
  std::int64_t controller_rx_ns_ = 0;        // when the supervisor last heard from it
  std::uint64_t last_commands_seq_ = 0;
  bool have_commands_ = false;
  std::uint64_t commands_limited_ = 0;
  std::uint64_t setpoints_vetted_ = 0;
  std::uint64_t setpoints_clamped_ = 0;
  std::uint64_t setpoints_rejected_ = 0;
  std::uint8_t last_clamp_motor_ = 0;
  interfaces::SetpointField last_clamp_field_ = interfaces::SetpointField::kNone;
  double last_clamp_requested_ = 0.0;
  double last_clamp_applied_ = 0.0;
};

}  // namespace focrt::robot
