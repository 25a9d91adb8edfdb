// Shared-memory message types: the contracts between the host processes (can-transport, impedance,
// supervisor, telemetry). Every type is a plain, trivially copyable, fixed-capacity struct that iceoryx
// places in shared memory as is, so a reader in another process sees exactly these bytes. Each message
// starts with a version word: bump the type's kVersion whenever its layout changes, and readers reject a
// sample whose version differs. This header must never contain pointers, std::string, std::vector or
// anything else that refers to memory outside the struct.
//
// Units are in the field names. Times are CLOCK_MONOTONIC nanoseconds (`_ns`). Positions, velocities and
// torques in every message (MotorStates, JointCommands, MotorCommands) are in joint space: radians and
// N·m at the joint, with the deployment's direction and gear ratio already applied. focrt-can-transport is
// the only place that converts to and from the controllers' own units (revolutions at the motor's output
// shaft, moteus sign convention): libs/transport/include/focrt/transport/units.hpp. Every reader uses these
// values as they are (the supervisor, the controller, focrt-telemetry's DDS topics including rt/joint_states,
// focrt status and the launcher's probe): none applies a direction or gear ratio again. Currents, voltages,
// temperatures and the kp/kd scales are the controller's own quantities and are never converted.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "focrt/protocol/mode.hpp"

namespace focrt::interfaces {

// Fixed capacity of every per-motor array: the 12-motor quadruped plus headroom.
inline constexpr std::size_t kMaxMotors = 16;

// moteus mode numbers: the protocol's one mode enum (one byte); MotorStates report them, MotorCommands
// request a subset.
using MotorMode = protocol::Mode;
static_assert(std::is_same_v<std::underlying_type_t<MotorMode>, std::uint8_t> && sizeof(MotorMode) == 1);

// ---------------------------------------------------------------------------------------------------------
// MotorStates: published once per cycle by focrt-can-transport, one entry per configured motor.
struct MotorState {
  std::uint8_t id = 0;                   // CAN id 1..126; 0 = unused slot
  MotorMode mode = MotorMode::kStopped;  // as reported by the controller
  std::uint8_t fault = 0;                // moteus fault code (0 = none, 32.. fatal, 96.. limit)
  std::uint8_t stale = 1;                // 1 = no valid reply this cycle; the values are the last good ones
  std::uint32_t consecutive_missed_replies = 0;
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double torque_Nm = 0.0;
  double q_current_A = 0.0;
  double d_current_A = 0.0;
  double voltage_V = 0.0;          // bus voltage at the controller
  double motor_temp_C = 0.0;       // winding temperature
  double board_temp_C = 0.0;       // FET / board temperature
  std::int64_t reply_time_ns = 0;  // when this motor's reply was received
};

struct MotorStates {
  static constexpr std::uint32_t kObserverRingSlots = 256;  // observers read it (ipc/observer_ring.hpp)
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint32_t motor_count = 0;     // valid entries in motors[0 .. motor_count)
  std::uint64_t seq = 0;             // cycle sequence number, +1 per published sample
  std::int64_t sample_time_ns = 0;   // cycle start: when the queries were sent
  std::int64_t publish_time_ns = 0;  // just before publish
  std::array<MotorState, kMaxMotors> motors{};
};

// ---------------------------------------------------------------------------------------------------------
// JointCommands: the controller's (focrt-impedance) wish, in joint space, unvetted. Only the supervisor
// reads it; it never reaches a motor without passing the supervisor's limits.
enum class JointCommandMode : std::uint8_t {
  kNone = 0,      // no command for this joint: the supervisor stops it
  kTorque = 1,    // torque_Nm only (sent as position mode with kp_scale = kd_scale = 0 + feed-forward)
  kPosition = 2,  // moteus position/impedance: position, velocity, kp/kd scales, feed-forward torque
};

struct JointCommand {
  std::uint8_t motor_id = 0;
  JointCommandMode mode = JointCommandMode::kNone;
  std::uint8_t reserved[6] = {};
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double feedforward_torque_Nm = 0.0;  // the torque in kTorque mode
  double kp_scale = 0.0;               // multiplies the firmware's servo.pid_position.kp
  double kd_scale = 0.0;               // multiplies the firmware's servo.pid_position.kd
  double max_torque_Nm = 0.0;          // requested clamp, <= the deployment's limit
};

struct JointCommands {
  static constexpr std::uint32_t kObserverRingSlots = 256;  // observers read it (ipc/observer_ring.hpp)
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint32_t joint_count = 0;
  std::uint64_t seq = 0;
  std::uint64_t source_seq = 0;            // MotorStates.seq this was computed from
  std::int64_t source_sample_time_ns = 0;  // MotorStates.sample_time_ns this was computed from
  std::int64_t publish_time_ns = 0;
  std::array<JointCommand, kMaxMotors> joints{};
};

// ---------------------------------------------------------------------------------------------------------
// MotorCommands: vetted commands, published only by focrt-supervisor; the transport sends nothing else.
struct MotorCommand {
  std::uint8_t id = 0;
  MotorMode mode = MotorMode::kStopped;  // kStopped, kPosition, kCurrent, kZeroVelocity or kBrake
  std::uint8_t limited = 0;              // 1 = the supervisor clamped this command
  std::uint8_t reserved[5] = {};
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double feedforward_torque_Nm = 0.0;
  double kp_scale = 0.0;
  double kd_scale = 0.0;
  double max_torque_Nm = 0.0;
  double q_current_A = 0.0;         // kCurrent only
  double d_current_A = 0.0;         // kCurrent only
  double watchdog_timeout_s = 0.0;  // per-command firmware watchdog (register 0x027)
};

struct MotorCommands {
  static constexpr std::uint32_t kObserverRingSlots = 256;  // observers read it (ipc/observer_ring.hpp)
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint32_t motor_count = 0;
  std::uint64_t seq = 0;
  std::uint64_t source_seq = 0;            // MotorStates.seq the controller used
  std::int64_t source_sample_time_ns = 0;  // its sample time: end-to-end latency = transport receive − this
  std::int64_t publish_time_ns = 0;
  std::array<MotorCommand, kMaxMotors> motors{};
};

// ---------------------------------------------------------------------------------------------------------
// ControllerHeartbeat: published by the controller every cycle, even when it has nothing new to command,
// so the supervisor can tell "alive but idle" from "dead or late".
struct ControllerHeartbeat {
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint32_t healthy = 1;  // 0 = the controller knows it cannot compute valid commands
  std::uint64_t seq = 0;
  std::uint64_t source_seq = 0;  // last MotorStates.seq processed
  std::int64_t publish_time_ns = 0;
};

// ---------------------------------------------------------------------------------------------------------
// SupervisorStatus: the supervisor's state machine and per-motor verdicts.
enum class SupervisorState : std::uint8_t {
  kBoot = 0,
  kConfiguring = 1,  // pushing each motor's firmware config and reading it back
  kArmed = 2,        // configured, motors stopped, waiting for the controller
  kRunning = 3,      // forwarding vetted controller commands
  kFault = 4,        // a fault was detected; the safe action is being commanded
  kSafe = 5,         // safe action in force, latched until restart
};

// The state's name as focrt status, focrt echo and the tests print it; "?" for a number that is no state.
[[nodiscard]] constexpr const char* supervisor_state_name(SupervisorState s) {
  switch (s) {
    case SupervisorState::kBoot:
      return "boot";
    case SupervisorState::kConfiguring:
      return "configuring";
    case SupervisorState::kArmed:
      return "armed";
    case SupervisorState::kRunning:
      return "running";
    case SupervisorState::kFault:
      return "fault";
    case SupervisorState::kSafe:
      return "safe";
  }
  return "?";
}

enum class SafeAction : std::uint8_t { kStop = 0, kDamp = 1 };

enum class FaultReason : std::uint8_t {
  kNone = 0,
  kMotorFault = 1,        // a motor reported a fault code
  kMotorStale = 2,        // a motor stopped replying
  kHeartbeatTimeout = 3,  // the controller's heartbeat is missing or late
  kLimitViolation = 4,    // a measured value outside its hard limit
  kConfigFailed = 5,      // firmware configuration could not be written or read back
  kOverTemperature = 6,   // host-side thermal model
  kShutdown = 7,          // SIGTERM / SIGINT
};

// The reason's name as focrt status, focrt launch, focrt echo and the benchmarks print it; "?" for a number
// that is no reason.
[[nodiscard]] constexpr const char* fault_reason_name(FaultReason r) {
  switch (r) {
    case FaultReason::kNone:
      return "none";
    case FaultReason::kMotorFault:
      return "motor fault";
    case FaultReason::kMotorStale:
      return "motor stale";
    case FaultReason::kHeartbeatTimeout:
      return "controller heartbeat timeout";
    case FaultReason::kLimitViolation:
      return "limit violation";
    case FaultReason::kConfigFailed:
      return "configuration failed";
    case FaultReason::kOverTemperature:
      return "over-temperature (host model)";
    case FaultReason::kShutdown:
      return "shutdown";
  }
  return "?";
}

// Bits of SupervisorMotorStatus::flags.
inline constexpr std::uint16_t kFlagFault = 1u << 0;
inline constexpr std::uint16_t kFlagStale = 1u << 1;
inline constexpr std::uint16_t kFlagTorqueLimited = 1u << 2;
inline constexpr std::uint16_t kFlagCurrentLimited = 1u << 3;
inline constexpr std::uint16_t kFlagVelocityLimit = 1u << 4;
inline constexpr std::uint16_t kFlagPositionLimit = 1u << 5;
inline constexpr std::uint16_t kFlagThermalLimit = 1u << 6;
inline constexpr std::uint16_t kFlagConfigured = 1u << 7;
inline constexpr std::uint16_t kFlagSetpointClamped = 1u << 8;  // this motor's latest setpoint was clamped

// A value of a JointSetpoint the supervisor clamped (SupervisorStatus::last_setpoint_clamp_field).
enum class SetpointField : std::uint8_t {
  kNone = 0,
  kPosition = 1,           // outside [position_min_rad, position_max_rad]
  kVelocity = 2,           // |velocity| above velocity_limit_rad_s
  kFeedforwardTorque = 3,  // |torque| above the supervisor's torque limit now
};

struct SupervisorMotorStatus {
  std::uint8_t id = 0;
  std::uint8_t fault = 0;  // last fault code reported by this motor
  std::uint16_t flags = 0;
  std::uint32_t reserved = 0;
  double estimated_winding_temp_C = 0.0;  // host-side thermal model (second opinion)
};

struct SupervisorStatus {
  static constexpr std::uint32_t kObserverRingSlots = 64;  // observers read it (ipc/observer_ring.hpp)
  static constexpr std::uint32_t kVersion = 2;
  std::uint32_t version = kVersion;
  std::uint32_t motor_count = 0;
  std::uint64_t seq = 0;
  std::int64_t publish_time_ns = 0;
  SupervisorState state = SupervisorState::kBoot;
  SafeAction safe_action = SafeAction::kStop;
  FaultReason fault_reason = FaultReason::kNone;
  std::uint8_t faulted_motor_id = 0;  // 0 = not a motor fault
  std::uint8_t fault_code = 0;        // that motor's moteus fault code
  std::uint8_t reserved[3] = {};
  std::int64_t fault_time_ns = 0;
  std::int64_t last_heartbeat_age_ns = 0;
  std::uint64_t commands_limited = 0;  // commands clamped since start
  // Setpoints (JointSetpoints, only when the deployment enables them): vetted by the supervisor before the
  // controller may use them. Counted since start.
  std::uint64_t setpoints_vetted = 0;    // samples vetted and forwarded (clamped or not)
  std::uint64_t setpoints_clamped = 0;   // of those, samples with at least one value clamped
  std::uint64_t setpoints_rejected = 0;  // samples not forwarded (unknown motor, non-finite value, bad count)
  std::uint8_t last_setpoint_clamp_motor_id = 0;  // 0 = no setpoint clamped yet
  SetpointField last_setpoint_clamp_field = SetpointField::kNone;
  std::uint8_t reserved2[6] = {};
  // The last clamp: the value asked for and the limit applied, in the field's unit (rad, rad/s or N·m).
  double last_setpoint_clamp_requested = 0.0;
  double last_setpoint_clamp_applied = 0.0;
  std::array<SupervisorMotorStatus, kMaxMotors> motors{};
};

// ---------------------------------------------------------------------------------------------------------
// JointSetpoints: a joint-space reference from outside the robot (DDS rt/focrt/<robot>/setpoints), only
// when the deployment sets telemetry.setpoints_enabled. Two topics carry it:
//   "JointSetpoints"        published by focrt-telemetry: every accepted DDS sample, joint names resolved to
//                           motor ids, numbers checked finite, but NOT limited; only the supervisor reads it;
//   "JointSetpoints.vetted" published by focrt-supervisor: the same sample with every value clamped into the
//                           deployment's limits (position range, velocity limit, torque limit now); the only
//                           setpoint topic focrt-impedance reads.
// Per joint: the impedance law's reference θref (position_rad), ωref (velocity_rad_s), τff
// (feedforward_torque_Nm), joint units like every other message. A sample names the joints it sets.
inline constexpr const char* kVettedSetpointsSuffix = "vetted";

// Bits of JointSetpoint::clamped (vetted samples only).
inline constexpr std::uint8_t kSetpointClampedPosition = 1u << 0;
inline constexpr std::uint8_t kSetpointClampedVelocity = 1u << 1;
inline constexpr std::uint8_t kSetpointClampedTorque = 1u << 2;

struct JointSetpoint {
  std::uint8_t motor_id = 0;
  std::uint8_t clamped = 0;  // kSetpointClamped* bits the supervisor applied (0 on the raw topic)
  std::uint8_t reserved[6] = {};
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double feedforward_torque_Nm = 0.0;
};

struct JointSetpoints {
  static constexpr std::uint32_t kObserverRingSlots = 64;  // observers read it (ipc/observer_ring.hpp)
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint32_t joint_count = 0;            // valid entries in joints[0 .. joint_count)
  std::uint64_t seq = 0;                    // +1 per sample on this topic
  std::uint64_t source_seq = 0;             // raw: the DDS Setpoints.seq; vetted: the raw JointSetpoints.seq
  std::int64_t source_publish_time_ns = 0;  // the DDS sample's publish_time_ns (the sender's clock)
  std::int64_t receive_time_ns =
      0;  // when focrt-telemetry took it from DDS: the setpoint's age counts from here
  std::int64_t publish_time_ns = 0;  // just before publish (on each topic)
  std::array<JointSetpoint, kMaxMotors> joints{};
};

// ---------------------------------------------------------------------------------------------------------
// LoopStats: each process's loop health, published at a low rate (e.g. 1-10 Hz) by every RT process.
// The latency histogram is carried whole (bucket layout of focrt::rt::LatencyHistogram) so telemetry can
// plot it; the percentiles are the process's own summary of the same data.
inline constexpr std::size_t kLoopStatsHistogramBuckets = 461;  // == rt::LatencyHistogram::kBucketCount
inline constexpr std::size_t kProcessNameCapacity = 32;

struct LatencySummary {
  std::uint64_t count = 0;
  std::int64_t p50_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t p999_ns = 0;
  std::int64_t max_ns = 0;
  std::int64_t mean_ns = 0;
};

struct LoopStats {
  static constexpr std::uint32_t kObserverRingSlots = 8;  // observers read it (ipc/observer_ring.hpp)
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint32_t pid = 0;
  std::array<char, kProcessNameCapacity> process{};  // NUL-terminated process name
  std::uint64_t seq = 0;
  std::int64_t publish_time_ns = 0;
  std::int64_t period_ns = 0;
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;         // cycles whose work ended after the next deadline
  std::uint64_t missed_periods = 0;   // whole periods skipped by re-anchoring (periodic loops)
  std::uint64_t deadline_misses = 0;  // data-triggered loops: no data within the deadline
  std::uint64_t dropped_samples = 0;  // samples lost on this process's input queues
  std::uint8_t realtime = 0;          // 1 = running SCHED_FIFO as configured; 0 = development fallback
  std::uint8_t reserved[7] = {};
  LatencySummary wake_latency;  // timer/data wake-up lateness
  LatencySummary cycle_time;    // work time per cycle
  std::array<std::uint64_t, kLoopStatsHistogramBuckets> cycle_time_buckets{};
};

// ---------------------------------------------------------------------------------------------------------
// Contract checks: these types go into shared memory verbatim.
template <class T>
inline constexpr bool kIsShmMessage = std::is_trivially_copyable_v<T>&& std::is_standard_layout_v<T>;

static_assert(kIsShmMessage<MotorStates> && sizeof(MotorState) == 80 && sizeof(MotorStates) == 32 + 16 * 80);
static_assert(kIsShmMessage<JointCommands> && sizeof(JointCommand) == 56 &&
              sizeof(JointCommands) == 40 + 16 * 56);
static_assert(kIsShmMessage<MotorCommands> && sizeof(MotorCommand) == 80 &&
              sizeof(MotorCommands) == 40 + 16 * 80);
static_assert(kIsShmMessage<ControllerHeartbeat> && sizeof(ControllerHeartbeat) == 32);
static_assert(kIsShmMessage<SupervisorStatus> && sizeof(SupervisorMotorStatus) == 16 &&
              sizeof(SupervisorStatus) == 104 + 16 * 16);
static_assert(kIsShmMessage<JointSetpoints> && sizeof(JointSetpoint) == 32 &&
              sizeof(JointSetpoints) == 48 + 16 * 32);
static_assert(kIsShmMessage<LoopStats> && sizeof(LatencySummary) == 48 &&
              sizeof(LoopStats) == 112 + 2 * 48 + 461 * 8);

// Topic names: the last element of the iceoryx service description {"focrt", <robot>, <topic>}.
template <class T>
struct TopicName;
template <>
struct TopicName<MotorStates> {
  static constexpr const char* kValue = "MotorStates";
};
template <>
struct TopicName<JointCommands> {
  static constexpr const char* kValue = "JointCommands";
};
template <>
struct TopicName<MotorCommands> {
  static constexpr const char* kValue = "MotorCommands";
};
template <>
struct TopicName<ControllerHeartbeat> {
  static constexpr const char* kValue = "ControllerHeartbeat";
};
template <>
struct TopicName<SupervisorStatus> {
  static constexpr const char* kValue = "SupervisorStatus";
};
template <>
struct TopicName<JointSetpoints> {
  static constexpr const char* kValue = "JointSetpoints";
};
template <>
struct TopicName<LoopStats> {
  static constexpr const char* kValue = "LoopStats";
};

}  // namespace focrt::interfaces
