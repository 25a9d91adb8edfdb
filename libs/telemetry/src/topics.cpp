#include "focrt/telemetry/topics.hpp"

#include "focrt/telemetry/endpoint.hpp"

namespace focrt::telemetry {

const char* short_name(TopicKind kind) noexcept {
  switch (kind) {
    case TopicKind::kMotorStates:
      return "motor_states";
    case TopicKind::kJointState:
      return "joint_states";
    case TopicKind::kMotorCommands:
      return "motor_commands";
    case TopicKind::kJointCommands:
      return "joint_commands";
    case TopicKind::kSupervisorStatus:
      return "supervisor_status";
    case TopicKind::kFaultEvent:
      return "faults";
    case TopicKind::kLoopStats:
      return "loop_stats";
    case TopicKind::kSetpoints:
      return "setpoints";
  }
  return "?";
}

std::optional<TopicKind> kind_from_short_name(std::string_view name) noexcept {
  for (TopicKind k : kAllTopicKinds) {
    if (name == short_name(k)) return k;
  }
  return std::nullopt;
}

std::string dds_topic_name(TopicKind kind, std::string_view robot) {
  if (kind == TopicKind::kJointState) return "rt/joint_states";
  std::string name = "rt/focrt/";
  name += robot;
  name += '/';
  name += short_name(kind);
  return name;
}

const dds_topic_descriptor_t* descriptor(TopicKind kind) noexcept {
  return with_sample_type(kind, []<class T>(std::type_identity<T>) { return DdsType<T>::desc(); });
}

namespace detail {

bool create_endpoint(dds_entity_t participant, const dds_topic_descriptor_t* desc,
                     const std::string& topic_name, const QosSpec& spec, bool is_writer, dds_entity_t* topic,
                     dds_entity_t* endpoint, std::string* error) {
  const QosPtr qos = make_qos(spec);
  *topic = dds_create_topic(participant, desc, topic_name.c_str(), nullptr, nullptr);
  if (*topic < 0) {
    if (error) *error = "cannot create topic " + topic_name + ": " + dds_strretcode(*topic);
    *topic = 0;
    return false;
  }
  *endpoint = is_writer ? dds_create_writer(participant, *topic, qos.get(), nullptr)
                        : dds_create_reader(participant, *topic, qos.get(), nullptr);
  if (*endpoint < 0) {
    if (error) {
      *error = std::string("cannot create ") + (is_writer ? "writer" : "reader") + " on " + topic_name +
               ": " + dds_strretcode(*endpoint);
    }
    *endpoint = 0;
    delete_entity(topic);
    return false;
  }
  return true;
}

void delete_entity(dds_entity_t* entity) noexcept {
  if (*entity > 0) (void)dds_delete(*entity);
  *entity = 0;
}

}  // namespace detail
}  // namespace focrt::telemetry
