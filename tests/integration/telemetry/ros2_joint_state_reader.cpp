// Stand-in for a ROS 2 subscriber: reads rt/joint_states with a type generated from the ROS 2 .msg
// definitions (see CMakeLists.txt: with or without type information) and the plain Cyclone C API (nothing
// from focrt), with rclcpp's default QoS (reliable, keep-last 10, volatile), and prints each sample as one
// line:
//   JS <sec> <nanosec> <frame_id> <n> {<name> <position> <velocity> <effort>}×n
// Usage: ros2_joint_state_reader DOMAIN COUNT TIMEOUT_S. Prints READY once its reader exists.
#include <cstdio>
#include <cstdlib>

#include "dds/dds.h"
#include "ros2_joint_state.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DOMAIN COUNT TIMEOUT_S\n", argv[0]);
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const int count = std::atoi(argv[2]);
  const double timeout_s = std::atof(argv[3]);
  const char* xml =
      "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
      "<MaxAutoParticipantIndex>64</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
      "</Discovery></Domain></CycloneDDS>";
  if (dds_create_domain(domain, xml) < 0) return 3;
  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  const dds_entity_t topic = dds_create_topic(participant, &sensor_msgs_msg_dds__JointState__desc,
                                              "rt/joint_states", nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (participant < 0 || topic < 0 || reader < 0) return 4;
  const dds_entity_t ws = dds_create_waitset(participant);
  dds_waitset_attach(ws, dds_create_readcondition(reader, DDS_ANY_STATE), 0);
  std::printf("READY\n");
  std::fflush(stdout);

  const dds_time_t deadline = dds_time() + static_cast<dds_duration_t>(timeout_s * 1e9);
  int received = 0;
  while (received < count && dds_time() < deadline) {
    dds_waitset_wait_until(ws, nullptr, 0, deadline);
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* js = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
      std::printf("JS %d %u %s %u", js->header.stamp.sec, js->header.stamp.nanosec,
                  js->header.frame_id[0] ? js->header.frame_id : "-", js->name._length);
      for (uint32_t k = 0; k < js->name._length; ++k) {
        std::printf(" %s %.17g %.17g %.17g", js->name._buffer[k],
                    k < js->position._length ? js->position._buffer[k] : 0.0,
                    k < js->velocity._length ? js->velocity._buffer[k] : 0.0,
                    k < js->effort._length ? js->effort._buffer[k] : 0.0);
      }
      std::printf("\n");
      ++received;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  std::fflush(stdout);
  dds_delete(DDS_CYCLONEDDS_HANDLE);
  return received >= count ? 0 : 1;
}
