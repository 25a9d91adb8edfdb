// Conversions from the shared-memory messages (interfaces/messages.hpp) to DDS samples. Each converter
// owns one DDS sample whose sequence buffers (and, for JointState, name strings) are allocated once at
// construction; convert() only overwrites numbers and lengths, so the bridge's per-sample path allocates
// nothing on the focrt side (Cyclone's serializer has its own buffers). Converters are not thread-safe
// and the reference convert() returns is valid until the next call. They never validate physics and never
// scale: every message is in joint units already, so values pass through unchanged.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt_msgs.h"
#include "ros2_sensor_msgs.h"

namespace focrt::telemetry {

// A deployment motor's joint name. Only the name: MotorStates already carry joint units (the deployment's
// direction and gear ratio are applied by focrt-can-transport alone), so no converter scales a value.
struct JointMapping {
  std::string joint_name;
  std::uint8_t motor_id = 0;
};

// Motor id → joint name (the focrt topics name each motor's joint beside its id).
[[nodiscard]] const char* joint_name_for(const std::vector<JointMapping>& joints,
                                         std::uint8_t motor_id) noexcept;

// Copies at most `capacity - 1` bytes and always NUL-terminates.
void copy_bounded(char* dst, std::size_t capacity, const char* src) noexcept;

class MotorStatesConverter {
 public:
  explicit MotorStatesConverter(std::vector<JointMapping> joints = {});
  ~MotorStatesConverter();
  MotorStatesConverter(const MotorStatesConverter&) = delete;
  MotorStatesConverter& operator=(const MotorStatesConverter&) = delete;

  const focrt_msg_MotorStates& convert(const interfaces::MotorStates& in,
                                       std::int64_t dds_publish_time_ns) noexcept;

 private:
  std::vector<JointMapping> joints_;
  std::array<focrt_msg_MotorState, interfaces::kMaxMotors> buf_{};
  focrt_msg_MotorStates out_{};
};

class MotorCommandsConverter {
 public:
  MotorCommandsConverter();
  ~MotorCommandsConverter();
  MotorCommandsConverter(const MotorCommandsConverter&) = delete;
  MotorCommandsConverter& operator=(const MotorCommandsConverter&) = delete;

  const focrt_msg_MotorCommands& convert(const interfaces::MotorCommands& in,
                                         std::int64_t dds_publish_time_ns) noexcept;

 private:
  std::array<focrt_msg_MotorCommand, interfaces::kMaxMotors> buf_{};
  focrt_msg_MotorCommands out_{};
};

class JointCommandsConverter {
 public:
  explicit JointCommandsConverter(std::vector<JointMapping> joints = {});
  ~JointCommandsConverter();
  JointCommandsConverter(const JointCommandsConverter&) = delete;
  JointCommandsConverter& operator=(const JointCommandsConverter&) = delete;

  const focrt_msg_JointCommands& convert(const interfaces::JointCommands& in,
                                         std::int64_t dds_publish_time_ns) noexcept;

 private:
  std::vector<JointMapping> joints_;
  std::array<focrt_msg_JointCommand, interfaces::kMaxMotors> buf_{};
  focrt_msg_JointCommands out_{};
};

class SupervisorStatusConverter {
 public:
  SupervisorStatusConverter();
  ~SupervisorStatusConverter();
  SupervisorStatusConverter(const SupervisorStatusConverter&) = delete;
  SupervisorStatusConverter& operator=(const SupervisorStatusConverter&) = delete;

  const focrt_msg_SupervisorStatus& convert(const interfaces::SupervisorStatus& in,
                                            std::int64_t dds_publish_time_ns) noexcept;

 private:
  std::array<focrt_msg_SupervisorMotorStatus, interfaces::kMaxMotors> buf_{};
  focrt_msg_SupervisorStatus out_{};
};

class LoopStatsConverter {
 public:
  LoopStatsConverter();
  ~LoopStatsConverter();
  LoopStatsConverter(const LoopStatsConverter&) = delete;
  LoopStatsConverter& operator=(const LoopStatsConverter&) = delete;

  const focrt_msg_LoopStats& convert(const interfaces::LoopStats& in,
                                     std::int64_t dds_publish_time_ns) noexcept;

 private:
  std::array<std::uint64_t, 512> buf_{};  // the IDL bound of cycle_time_buckets
  focrt_msg_LoopStats out_{};
};

// ROS 2 sensor_msgs/msg/JointState from MotorStates: one entry per mapped joint, in the order of `joints`
// (names are fixed, so the name sequence is built once); position, velocity and effort are the
// MotorState's position_rad, velocity_rad_s and torque_Nm as they are (joint units, REP 103: rad, rad/s,
// N·m). A mapped motor missing from a sample reports
// NaN position/velocity/effort (ROS 2's convention for "unknown"). header.stamp is the sample time on the
// wall clock: sample_time_ns (CLOCK_MONOTONIC) + realtime_minus_monotonic_ns, because ROS 2 stamps use
// system time.
class JointStateConverter {
 public:
  JointStateConverter(std::vector<JointMapping> joints, std::string frame_id = "");
  ~JointStateConverter();
  JointStateConverter(const JointStateConverter&) = delete;
  JointStateConverter& operator=(const JointStateConverter&) = delete;

  const sensor_msgs_msg_dds__JointState_& convert(const interfaces::MotorStates& in,
                                                  std::int64_t realtime_minus_monotonic_ns) noexcept;

 private:
  std::vector<JointMapping> joints_;
  std::string frame_id_;
  std::vector<std::string> names_;
  std::vector<char*> name_ptrs_;
  std::vector<double> position_;
  std::vector<double> velocity_;
  std::vector<double> effort_;
  sensor_msgs_msg_dds__JointState_ out_{};
};

// A fault as it appears: compares each MotorStates / SupervisorStatus with the previous one and fills a
// FaultEvent when a motor's fault code becomes non-zero (or changes), or the supervisor's fault reason or
// fault time changes while it reports a reason. Returns nullptr when nothing new happened.
class FaultDetector {
 public:
  const focrt_msg_FaultEvent* on_motor_states(const interfaces::MotorStates& in,
                                              std::int64_t now_ns) noexcept;
  const focrt_msg_FaultEvent* on_supervisor_status(const interfaces::SupervisorStatus& in,
                                                   std::int64_t now_ns) noexcept;
  [[nodiscard]] std::uint64_t events() const noexcept { return seq_; }

 private:
  std::uint8_t last_fault_[256] = {};
  std::uint8_t last_reason_ = 0;
  std::int64_t last_fault_time_ns_ = 0;
  std::uint64_t seq_ = 0;
  focrt_msg_FaultEvent out_{};
};

// The stamp conversion used by JointStateConverter: splits wall-clock ns into sec + nanosec (nanosec in
// [0, 1e9)).
[[nodiscard]] builtin_interfaces_msg_dds__Time_ to_ros_time(std::int64_t realtime_ns) noexcept;

// Current CLOCK_REALTIME − CLOCK_MONOTONIC in ns.
[[nodiscard]] std::int64_t realtime_minus_monotonic_ns() noexcept;
[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

}  // namespace focrt::telemetry
