// The QoS of every focrt DDS topic, chosen per topic in one table (qos_for) so writers, readers, echo,
// record and the docs agree. Reasons are in docs/telemetry.md; in short: states are reliable keep-last
// (a subscriber that keeps up sees every sample, one that stalls loses the oldest and never slows the
// writer), status and the latest fault are transient-local so a late subscriber sees them at once, loop
// statistics are best-effort (each sample supersedes the last). This unit must never block or allocate
// beyond the dds_qos_t it returns.
#pragma once

#include <cstdint>
#include <memory>

#include "dds/dds.h"

namespace focrt::telemetry {

enum class TopicKind : std::uint8_t {
  kMotorStates,
  kJointState,  // ROS 2 sensor_msgs/msg/JointState on rt/joint_states
  kMotorCommands,
  kJointCommands,
  kSupervisorStatus,
  kFaultEvent,
  kLoopStats,
  kSetpoints,
};

struct QosSpec {
  bool reliable = true;
  bool transient_local = false;
  std::int32_t depth = 1;  // KEEP_LAST depth (per instance)
  // How long a reliable write may wait for history space before it returns kTimeout. Keep-last writers
  // never wait for slow readers (old samples are replaced), so this bounds only pathological cases.
  std::int64_t max_blocking_time_ns = 1'000'000;
  // Offer only XCDR1 (plain CDR): what ROS 2 (rmw_cyclonedds) speaks.
  bool xcdr1_only = false;
};

// Defaults per topic. `state_depth` is the deployment's keep-last depth for the per-cycle topics
// (motor states, commands, joint states).
inline constexpr std::int32_t kDefaultStateDepth = 1000;  // 1 s of 1 kHz samples
[[nodiscard]] QosSpec qos_for(TopicKind kind, std::int32_t state_depth = kDefaultStateDepth);

struct QosDeleter {
  void operator()(dds_qos_t* qos) const noexcept { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

// A Cyclone QoS object carrying exactly the policies of `spec`.
[[nodiscard]] QosPtr make_qos(const QosSpec& spec);

// Reads back the policies of an entity (writer or reader) into a QosSpec; nullopt-like `ok` = false if
// the entity has no QoS.
struct EntityQos {
  bool ok = false;
  QosSpec spec;
};
[[nodiscard]] EntityQos entity_qos(dds_entity_t entity);

}  // namespace focrt::telemetry
