// The focrt DDS topic catalog: for each TopicKind its DDS topic name, its IDL type (generated C struct and
// topic descriptor) and a short name for the command line (`focrt echo motor_states`). focrt's own topics
// are rt/focrt/<robot>/<short name>; joint states use the ROS 2 name rt/joint_states so ROS 2 tools find
// them without remapping. This unit must never create DDS entities.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "dds/dds.h"
#include "focrt/telemetry/qos.hpp"
#include "focrt_msgs.h"
#include "ros2_sensor_msgs.h"

namespace focrt::telemetry {

inline constexpr std::array<TopicKind, 8> kAllTopicKinds{
    TopicKind::kMotorStates,   TopicKind::kJointState,       TopicKind::kMotorCommands,
    TopicKind::kJointCommands, TopicKind::kSupervisorStatus, TopicKind::kFaultEvent,
    TopicKind::kLoopStats,     TopicKind::kSetpoints};

// "motor_states", "joint_states", "motor_commands", "joint_commands", "supervisor_status", "faults",
// "loop_stats", "setpoints".
[[nodiscard]] const char* short_name(TopicKind kind) noexcept;
[[nodiscard]] std::optional<TopicKind> kind_from_short_name(std::string_view name) noexcept;

// Full DDS topic name: "rt/joint_states" or "rt/focrt/<robot>/<short name>".
[[nodiscard]] std::string dds_topic_name(TopicKind kind, std::string_view robot);

[[nodiscard]] const dds_topic_descriptor_t* descriptor(TopicKind kind) noexcept;

// Compile-time link from a generated C sample type to its descriptor.
template <class T>
struct DdsType;
template <>
struct DdsType<focrt_msg_MotorStates> {
  static const dds_topic_descriptor_t* desc() noexcept { return &focrt_msg_MotorStates_desc; }
};
template <>
struct DdsType<focrt_msg_MotorCommands> {
  static const dds_topic_descriptor_t* desc() noexcept { return &focrt_msg_MotorCommands_desc; }
};
template <>
struct DdsType<focrt_msg_JointCommands> {
  static const dds_topic_descriptor_t* desc() noexcept { return &focrt_msg_JointCommands_desc; }
};
template <>
struct DdsType<focrt_msg_SupervisorStatus> {
  static const dds_topic_descriptor_t* desc() noexcept { return &focrt_msg_SupervisorStatus_desc; }
};
template <>
struct DdsType<focrt_msg_FaultEvent> {
  static const dds_topic_descriptor_t* desc() noexcept { return &focrt_msg_FaultEvent_desc; }
};
template <>
struct DdsType<focrt_msg_LoopStats> {
  static const dds_topic_descriptor_t* desc() noexcept { return &focrt_msg_LoopStats_desc; }
};
template <>
struct DdsType<focrt_msg_Setpoints> {
  static const dds_topic_descriptor_t* desc() noexcept { return &focrt_msg_Setpoints_desc; }
};
template <>
struct DdsType<sensor_msgs_msg_dds__JointState_> {
  static const dds_topic_descriptor_t* desc() noexcept { return &sensor_msgs_msg_dds__JointState__desc; }
};

}  // namespace focrt::telemetry
