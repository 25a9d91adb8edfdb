// The focrt DDS topic catalog: for each TopicKind its DDS topic name, its IDL type (generated C struct and
// topic descriptor) and a short name for the command line (`focrt echo motor_states`). focrt's own topics
// are rt/focrt/<robot>/<short name>; joint states use the ROS 2 name rt/joint_states so ROS 2 tools find
// them without remapping. This unit must never create DDS entities.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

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

// Compile-time link from a generated C sample type to its descriptor: idlc names the descriptor of type
// T `T_desc`, so each specialisation is that name.
template <class T>
struct DdsType;
#define FOCRT_DDS_TYPE(T)                                                      \
  template <>                                                                  \
  struct DdsType<T> {                                                          \
    static const dds_topic_descriptor_t* desc() noexcept { return &T##_desc; } \
  }
FOCRT_DDS_TYPE(focrt_msg_MotorStates);
FOCRT_DDS_TYPE(sensor_msgs_msg_dds__JointState_);
FOCRT_DDS_TYPE(focrt_msg_MotorCommands);
FOCRT_DDS_TYPE(focrt_msg_JointCommands);
FOCRT_DDS_TYPE(focrt_msg_SupervisorStatus);
FOCRT_DDS_TYPE(focrt_msg_FaultEvent);
FOCRT_DDS_TYPE(focrt_msg_LoopStats);
FOCRT_DDS_TYPE(focrt_msg_Setpoints);
#undef FOCRT_DDS_TYPE

// The catalog's one link from a TopicKind to its generated C sample type T: returns
// fn(std::type_identity<T>{}) (a value-initialised result for a value outside the enum).
template <class Fn>
auto with_sample_type(TopicKind kind, Fn&& fn) {
  using Result = decltype(fn(std::type_identity<focrt_msg_MotorStates>{}));
  switch (kind) {
    case TopicKind::kMotorStates:
      return fn(std::type_identity<focrt_msg_MotorStates>{});
    case TopicKind::kJointState:
      return fn(std::type_identity<sensor_msgs_msg_dds__JointState_>{});
    case TopicKind::kMotorCommands:
      return fn(std::type_identity<focrt_msg_MotorCommands>{});
    case TopicKind::kJointCommands:
      return fn(std::type_identity<focrt_msg_JointCommands>{});
    case TopicKind::kSupervisorStatus:
      return fn(std::type_identity<focrt_msg_SupervisorStatus>{});
    case TopicKind::kFaultEvent:
      return fn(std::type_identity<focrt_msg_FaultEvent>{});
    case TopicKind::kLoopStats:
      return fn(std::type_identity<focrt_msg_LoopStats>{});
    case TopicKind::kSetpoints:
      return fn(std::type_identity<focrt_msg_Setpoints>{});
  }
  return Result{};
}

}  // namespace focrt::telemetry
