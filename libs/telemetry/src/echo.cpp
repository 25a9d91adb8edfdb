#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "focrt/interfaces/messages.hpp"
#include "focrt/protocol/mode.hpp"
#include "focrt/telemetry/convert.hpp"
#include "focrt/telemetry/deployment.hpp"
#include "focrt/telemetry/endpoint.hpp"
#include "focrt/telemetry/tools.hpp"

namespace focrt::telemetry {
namespace {

// The DDS samples carry the numbers as plain integers: a number outside the enum prints "?".
const char* mode_name(unsigned mode) {
  return mode < 16 ? protocol::mode_name(static_cast<protocol::Mode>(mode)) : "?";
}

const char* fault_reason_name(unsigned r) {
  return r < 8 ? interfaces::fault_reason_name(static_cast<interfaces::FaultReason>(r)) : "?";
}

double age_us(std::int64_t now_ns, std::int64_t then_ns) {
  return static_cast<double>(now_ns - then_ns) * 1e-3;
}

void print(std::FILE* o, const focrt_msg_MotorStates& s, std::int64_t now) {
  std::fprintf(o, "--- motor_states seq %" PRIu64 "  motors %u  dds latency %.1f us  sample age %.1f us\n",
               s.seq, s.motors._length, age_us(now, s.dds_publish_time_ns), age_us(now, s.sample_time_ns));
  for (std::uint32_t i = 0; i < s.motors._length; ++i) {
    const auto& m = s.motors._buffer[i];
    std::fprintf(o,
                 "  %3u %-14s %-12s fault %3u%s  pos %+9.4f rad  vel %+8.3f rad/s  torque %+7.3f Nm  "
                 "iq %+7.3f A  id %+6.3f A  %5.2f V  motor %5.1f C  board %5.1f C\n",
                 m.id, m.joint_name, mode_name(m.mode), m.fault, m.stale ? " STALE" : "", m.position_rad,
                 m.velocity_rad_s, m.torque_Nm, m.q_current_A, m.d_current_A, m.voltage_V, m.motor_temp_C,
                 m.board_temp_C);
  }
}

void print(std::FILE* o, const focrt_msg_MotorCommands& s, std::int64_t now) {
  std::fprintf(o, "--- motor_commands seq %" PRIu64 "  from states seq %" PRIu64 "  dds latency %.1f us\n",
               s.seq, s.source_seq, age_us(now, s.dds_publish_time_ns));
  for (std::uint32_t i = 0; i < s.motors._length; ++i) {
    const auto& m = s.motors._buffer[i];
    std::fprintf(
        o,
        "  %3u %-12s%s pos %+9.4f rad  vel %+8.3f rad/s  ff %+7.3f Nm  kp %.3f  kd %.3f  max %.2f Nm  "
        "iq %+.3f A  id %+.3f A\n",
        m.id, mode_name(m.mode), m.limited ? " LIMITED" : "", m.position_rad, m.velocity_rad_s,
        m.feedforward_torque_Nm, m.kp_scale, m.kd_scale, m.max_torque_Nm, m.q_current_A, m.d_current_A);
  }
}

void print(std::FILE* o, const focrt_msg_JointCommands& s, std::int64_t now) {
  std::fprintf(o, "--- joint_commands seq %" PRIu64 "  from states seq %" PRIu64 "  dds latency %.1f us\n",
               s.seq, s.source_seq, age_us(now, s.dds_publish_time_ns));
  static const char* const kModes[] = {"none", "torque", "position"};
  for (std::uint32_t i = 0; i < s.joints._length; ++i) {
    const auto& j = s.joints._buffer[i];
    std::fprintf(o, "  %3u %-14s %-8s pos %+9.4f rad  vel %+8.3f rad/s  ff %+7.3f Nm  kp %.3f  kd %.3f\n",
                 j.motor_id, j.joint_name, j.mode < 3 ? kModes[j.mode] : "?", j.position_rad,
                 j.velocity_rad_s, j.feedforward_torque_Nm, j.kp_scale, j.kd_scale);
  }
}

void print(std::FILE* o, const focrt_msg_SupervisorStatus& s, std::int64_t) {
  std::fprintf(o,
               "--- supervisor_status seq %" PRIu64
               "  state %s  safe action %s  fault %s (motor %u code %u)  "
               "heartbeat age %.1f us  commands limited %" PRIu64 "\n",
               s.seq, interfaces::supervisor_state_name(static_cast<interfaces::SupervisorState>(s.state)),
               s.safe_action ? "damp" : "stop", fault_reason_name(s.fault_reason), s.faulted_motor_id,
               s.fault_code, static_cast<double>(s.last_heartbeat_age_ns) * 1e-3, s.commands_limited);
  if (s.setpoints_vetted != 0 || s.setpoints_rejected != 0) {
    static const char* const kFields[] = {"none", "position", "velocity", "feed-forward torque"};
    std::fprintf(o,
                 "  setpoints vetted %" PRIu64 "  clamped %" PRIu64 "  rejected %" PRIu64
                 "  last clamp: motor %u %s %+.4f -> %+.4f\n",
                 s.setpoints_vetted, s.setpoints_clamped, s.setpoints_rejected,
                 s.last_setpoint_clamp_motor_id,
                 s.last_setpoint_clamp_field < 4 ? kFields[s.last_setpoint_clamp_field] : "?",
                 s.last_setpoint_clamp_requested, s.last_setpoint_clamp_applied);
  }
  for (std::uint32_t i = 0; i < s.motors._length; ++i) {
    const auto& m = s.motors._buffer[i];
    std::fprintf(o, "  %3u fault %3u flags 0x%04x  winding (model) %5.1f C\n", m.id, m.fault, m.flags,
                 m.estimated_winding_temp_C);
  }
}

void print(std::FILE* o, const focrt_msg_FaultEvent& s, std::int64_t) {
  std::fprintf(o, "--- fault #%" PRIu64 "  %s  motor %u  code %u  reason %s  at %" PRId64 " ns: %s\n", s.seq,
               s.source ? "supervisor" : "motor", s.motor_id, s.fault_code, fault_reason_name(s.fault_reason),
               s.time_ns, s.description);
}

void print(std::FILE* o, const focrt_msg_LoopStats& s, std::int64_t) {
  std::fprintf(
      o,
      "--- loop_stats %s (pid %u)%s  period %.1f us  cycles %" PRIu64 "  overruns %" PRIu64
      "  missed %" PRIu64 "  deadline misses %" PRIu64 "  dropped %" PRIu64
      "\n"
      "  wake latency p50 %.1f  p99 %.1f  max %.1f us   cycle time p50 %.1f  p99 %.1f  max %.1f us\n",
      s.process, s.pid, s.realtime ? " SCHED_FIFO" : " (not real-time)",
      static_cast<double>(s.period_ns) * 1e-3, s.cycles, s.overruns, s.missed_periods, s.deadline_misses,
      s.dropped_samples, static_cast<double>(s.wake_latency.p50_ns) * 1e-3,
      static_cast<double>(s.wake_latency.p99_ns) * 1e-3, static_cast<double>(s.wake_latency.max_ns) * 1e-3,
      static_cast<double>(s.cycle_time.p50_ns) * 1e-3, static_cast<double>(s.cycle_time.p99_ns) * 1e-3,
      static_cast<double>(s.cycle_time.max_ns) * 1e-3);
}

void print(std::FILE* o, const focrt_msg_Setpoints& s, std::int64_t) {
  std::fprintf(o, "--- setpoints seq %" PRIu64 "  joints %u\n", s.seq, s.joints._length);
  for (std::uint32_t i = 0; i < s.joints._length; ++i) {
    const auto& j = s.joints._buffer[i];
    std::fprintf(o, "  %-14s pos %+9.4f rad  vel %+8.3f rad/s  ff %+7.3f Nm\n", j.joint_name, j.position_rad,
                 j.velocity_rad_s, j.feedforward_torque_Nm);
  }
}

void print(std::FILE* o, const sensor_msgs_msg_dds__JointState_& s, std::int64_t) {
  std::fprintf(o, "--- joint_states stamp %d.%09u  frame '%s'  joints %u\n", s.header.stamp.sec,
               s.header.stamp.nanosec, s.header.frame_id ? s.header.frame_id : "", s.name._length);
  for (std::uint32_t i = 0; i < s.name._length; ++i) {
    auto at = [i](const dds_sequence_double& q) {
      return i < q._length ? q._buffer[i] : std::numeric_limits<double>::quiet_NaN();
    };
    std::fprintf(o, "  %-14s pos %+9.4f  vel %+8.3f  effort %+7.3f\n", s.name._buffer[i], at(s.position),
                 at(s.velocity), at(s.effort));
  }
}

template <class T>
int echo_loop(const EchoOptions& opt, const Participant& p, TopicKind kind, const std::string& name) {
  QosSpec spec = qos_for(kind);
  spec.depth = std::max<std::int32_t>(spec.depth, 100);
  std::string error;
  auto reader = Reader<T>::create(p, name, spec, &error);
  if (!reader) {
    std::fprintf(stderr, "focrt echo: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(stderr, "focrt echo: listening on %s (domain %u), Ctrl-C to stop\n", name.c_str(),
               p.domain_id());
  const std::int64_t start = monotonic_now_ns();
  std::uint64_t printed = 0;
  for (;;) {
    if (opt.should_stop && opt.should_stop()) break;
    if (opt.duration_s > 0.0 && static_cast<double>(monotonic_now_ns() - start) * 1e-9 >= opt.duration_s)
      break;
    if (reader->wait(DDS_MSECS(100)) != Status::kOk) continue;
    bool done = false;
    reader->take_each([&](const T& sample, const dds_sample_info_t&) {
      if (done) return;
      print(opt.out, sample, monotonic_now_ns());
      ++printed;
      if (opt.max_samples != 0 && printed >= opt.max_samples) done = true;
    });
    std::fflush(opt.out);
    if (done) break;
  }
  return 0;
}

}  // namespace

int run_echo(const EchoOptions& opt) {
  std::optional<TopicKind> kind = kind_from_short_name(opt.topic);
  std::string name;
  if (kind) {
    name = dds_topic_name(*kind, opt.robot);
  } else {
    // A full DDS name: the kind is its last path element (rt/focrt/<robot>/<short>, rt/joint_states).
    const auto slash = opt.topic.rfind('/');
    kind = kind_from_short_name(slash == std::string::npos ? opt.topic : opt.topic.substr(slash + 1));
    name = opt.topic;
  }
  if (!kind) {
    std::fprintf(stderr, "focrt echo: unknown topic '%s'; topics:", opt.topic.c_str());
    for (TopicKind k : kAllTopicKinds) std::fprintf(stderr, " %s", short_name(k));
    std::fprintf(stderr, "\n");
    return 2;
  }
  std::string error;
  auto participant = Participant::create(opt.dds, &error);
  if (!participant) {
    std::fprintf(stderr, "focrt echo: %s\n", error.c_str());
    return 1;
  }
  return with_sample_type(
      *kind, [&]<class T>(std::type_identity<T>) { return echo_loop<T>(opt, *participant, *kind, name); });
}

}  // namespace focrt::telemetry
