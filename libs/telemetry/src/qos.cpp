#include "focrt/telemetry/qos.hpp"

namespace focrt::telemetry {

QosSpec qos_for(TopicKind kind, std::int32_t state_depth) {
  QosSpec q;
  switch (kind) {
    case TopicKind::kMotorStates:
    case TopicKind::kMotorCommands:
    case TopicKind::kJointCommands:
      q.reliable = true;
      q.depth = state_depth;
      break;
    case TopicKind::kJointState:
      // rclcpp's default QoS is reliable keep-last 10 volatile; a reliable writer also serves best-effort
      // (sensor-data QoS) subscribers. XCDR1 only, as rmw_cyclonedds expects.
      q.reliable = true;
      q.depth = state_depth;
      q.xcdr1_only = true;
      break;
    case TopicKind::kSupervisorStatus:
    case TopicKind::kFaultEvent:
      q.reliable = true;
      q.transient_local = true;
      q.depth = 1;
      break;
    case TopicKind::kLoopStats:
      q.reliable = false;
      q.depth = 1;  // per process (the topic is keyed by process name)
      break;
    case TopicKind::kSetpoints:
      q.reliable = true;
      q.depth = 1;  // only the newest setpoint matters
      break;
  }
  return q;
}

QosPtr make_qos(const QosSpec& spec) {
  QosPtr qos(dds_create_qos());
  dds_qset_reliability(qos.get(), spec.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       spec.max_blocking_time_ns);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, spec.depth);
  dds_qset_durability(qos.get(),
                      spec.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (spec.transient_local) {
    // The writer keeps the same history for late joiners as for live readers.
    dds_qset_durability_service(qos.get(), 0, DDS_HISTORY_KEEP_LAST, spec.depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  if (spec.xcdr1_only) {
    const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(qos.get(), 1, &xcdr1);
  }
  return qos;
}

EntityQos entity_qos(dds_entity_t entity) {
  EntityQos out;
  QosPtr qos(dds_create_qos());
  if (dds_get_qos(entity, qos.get()) < 0) return out;
  dds_reliability_kind_t rel{};
  dds_duration_t blocking = 0;
  dds_history_kind_t hist{};
  std::int32_t depth = 0;
  dds_durability_kind_t dur{};
  if (!dds_qget_reliability(qos.get(), &rel, &blocking) || !dds_qget_history(qos.get(), &hist, &depth) ||
      !dds_qget_durability(qos.get(), &dur)) {
    return out;
  }
  out.spec.reliable = rel == DDS_RELIABILITY_RELIABLE;
  out.spec.max_blocking_time_ns = blocking;
  out.spec.depth = hist == DDS_HISTORY_KEEP_LAST ? depth : -1;  // -1 = keep-all
  out.spec.transient_local = dur == DDS_DURABILITY_TRANSIENT_LOCAL;
  std::uint32_t n = 0;
  dds_data_representation_id_t* values = nullptr;
  if (dds_qget_data_representation(qos.get(), &n, &values)) {
    out.spec.xcdr1_only = n == 1 && values[0] == DDS_DATA_REPRESENTATION_XCDR1;
    dds_free(values);
  }
  out.ok = true;
  return out;
}

}  // namespace focrt::telemetry
