#include "focrt/telemetry/convert.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

namespace focrt::telemetry {
namespace {

// A sequence over a caller-owned buffer: Cyclone must never free it (_release = false).
template <class Seq, class Elem>
void bind_sequence(Seq& seq, Elem* buffer, std::size_t capacity) noexcept {
  seq._buffer = buffer;
  seq._maximum = static_cast<std::uint32_t>(capacity);
  seq._length = 0;
  seq._release = false;
}

std::uint32_t clamp_count(std::uint32_t count, std::size_t capacity) noexcept {
  return static_cast<std::uint32_t>(std::min<std::size_t>(count, capacity));
}

// Fills the sequence bound to `buf` from the first `count` entries of `in` (at most the buffer's size):
// fill(in entry, out entry) for each, then the sequence's length.
template <class Seq, class Out, std::size_t N, class In, class Fill>
void fill_sequence(Seq& seq, std::array<Out, N>& buf, const In& in, std::uint32_t count,
                   Fill&& fill) noexcept {
  const std::uint32_t n = clamp_count(count, N);
  for (std::uint32_t i = 0; i < n; ++i) fill(in[i], buf[i]);
  seq._length = n;
}

}  // namespace

void copy_bounded(char* dst, std::size_t capacity, const char* src) noexcept {
  if (capacity == 0) return;
  std::size_t n = 0;
  if (src != nullptr) {
    while (n + 1 < capacity && src[n] != '\0') {
      dst[n] = src[n];
      ++n;
    }
  }
  dst[n] = '\0';
}

const char* joint_name_for(const std::vector<JointMapping>& joints, std::uint8_t motor_id) noexcept {
  for (const auto& j : joints) {
    if (j.motor_id == motor_id) return j.joint_name.c_str();
  }
  return "";
}

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t realtime_minus_monotonic_ns() noexcept {
  timespec rt{};
  clock_gettime(CLOCK_REALTIME, &rt);
  const std::int64_t mono = monotonic_now_ns();
  return static_cast<std::int64_t>(rt.tv_sec) * 1'000'000'000 + rt.tv_nsec - mono;
}

builtin_interfaces_msg_dds__Time_ to_ros_time(std::int64_t realtime_ns) noexcept {
  std::int64_t sec = realtime_ns / 1'000'000'000;
  std::int64_t nsec = realtime_ns % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    sec -= 1;
  }
  builtin_interfaces_msg_dds__Time_ t{};
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(nsec);
  return t;
}

// ---------------------------------------------------------------------------------------------------------
MotorStatesConverter::MotorStatesConverter(std::vector<JointMapping> joints) : joints_(std::move(joints)) {
  bind_sequence(out_.motors, buf_.data(), buf_.size());
}
MotorStatesConverter::~MotorStatesConverter() = default;

const focrt_msg_MotorStates& MotorStatesConverter::convert(const interfaces::MotorStates& in,
                                                           std::int64_t dds_publish_time_ns) noexcept {
  out_.seq = in.seq;
  out_.sample_time_ns = in.sample_time_ns;
  out_.publish_time_ns = in.publish_time_ns;
  out_.dds_publish_time_ns = dds_publish_time_ns;
  fill_sequence(out_.motors, buf_, in.motors, in.motor_count, [this](const auto& m, auto& o) {
    o.id = m.id;
    o.mode = static_cast<std::uint8_t>(m.mode);
    o.fault = m.fault;
    o.stale = m.stale != 0;
    o.consecutive_missed_replies = m.consecutive_missed_replies;
    copy_bounded(o.joint_name, sizeof(o.joint_name), joint_name_for(joints_, m.id));
    o.position_rad = m.position_rad;
    o.velocity_rad_s = m.velocity_rad_s;
    o.torque_Nm = m.torque_Nm;
    o.q_current_A = m.q_current_A;
    o.d_current_A = m.d_current_A;
    o.voltage_V = m.voltage_V;
    o.motor_temp_C = m.motor_temp_C;
    o.board_temp_C = m.board_temp_C;
    o.reply_time_ns = m.reply_time_ns;
  });
  return out_;
}

namespace {

// The fields MotorCommands and JointCommands share: the stream header (which sample they answer, when they
// were published) and each entry's targets, scales and torque limit.
template <class In, class Out>
void copy_command_stream_header(const In& in, Out& out, std::int64_t dds_publish_time_ns) noexcept {
  out.seq = in.seq;
  out.source_seq = in.source_seq;
  out.source_sample_time_ns = in.source_sample_time_ns;
  out.publish_time_ns = in.publish_time_ns;
  out.dds_publish_time_ns = dds_publish_time_ns;
}

template <class In, class Out>
void copy_command_targets(const In& in, Out& out) noexcept {
  out.position_rad = in.position_rad;
  out.velocity_rad_s = in.velocity_rad_s;
  out.feedforward_torque_Nm = in.feedforward_torque_Nm;
  out.kp_scale = in.kp_scale;
  out.kd_scale = in.kd_scale;
  out.max_torque_Nm = in.max_torque_Nm;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
MotorCommandsConverter::MotorCommandsConverter() {
  bind_sequence(out_.motors, buf_.data(), buf_.size());
}
MotorCommandsConverter::~MotorCommandsConverter() = default;

const focrt_msg_MotorCommands& MotorCommandsConverter::convert(const interfaces::MotorCommands& in,
                                                               std::int64_t dds_publish_time_ns) noexcept {
  copy_command_stream_header(in, out_, dds_publish_time_ns);
  fill_sequence(out_.motors, buf_, in.motors, in.motor_count, [](const auto& m, auto& o) {
    o.id = m.id;
    o.mode = static_cast<std::uint8_t>(m.mode);
    o.limited = m.limited != 0;
    copy_command_targets(m, o);
    o.q_current_A = m.q_current_A;
    o.d_current_A = m.d_current_A;
    o.watchdog_timeout_s = m.watchdog_timeout_s;
  });
  return out_;
}

// ---------------------------------------------------------------------------------------------------------
JointCommandsConverter::JointCommandsConverter(std::vector<JointMapping> joints)
    : joints_(std::move(joints)) {
  bind_sequence(out_.joints, buf_.data(), buf_.size());
}
JointCommandsConverter::~JointCommandsConverter() = default;

const focrt_msg_JointCommands& JointCommandsConverter::convert(const interfaces::JointCommands& in,
                                                               std::int64_t dds_publish_time_ns) noexcept {
  copy_command_stream_header(in, out_, dds_publish_time_ns);
  fill_sequence(out_.joints, buf_, in.joints, in.joint_count, [this](const auto& j, auto& o) {
    o.motor_id = j.motor_id;
    o.mode = static_cast<std::uint8_t>(j.mode);
    copy_bounded(o.joint_name, sizeof(o.joint_name), joint_name_for(joints_, j.motor_id));
    copy_command_targets(j, o);
  });
  return out_;
}

// ---------------------------------------------------------------------------------------------------------
SupervisorStatusConverter::SupervisorStatusConverter() {
  bind_sequence(out_.motors, buf_.data(), buf_.size());
}
SupervisorStatusConverter::~SupervisorStatusConverter() = default;

const focrt_msg_SupervisorStatus& SupervisorStatusConverter::convert(
    const interfaces::SupervisorStatus& in, std::int64_t dds_publish_time_ns) noexcept {
  out_.seq = in.seq;
  out_.publish_time_ns = in.publish_time_ns;
  out_.dds_publish_time_ns = dds_publish_time_ns;
  out_.state = static_cast<std::uint8_t>(in.state);
  out_.safe_action = static_cast<std::uint8_t>(in.safe_action);
  out_.fault_reason = static_cast<std::uint8_t>(in.fault_reason);
  out_.faulted_motor_id = in.faulted_motor_id;
  out_.fault_code = in.fault_code;
  out_.fault_time_ns = in.fault_time_ns;
  out_.last_heartbeat_age_ns = in.last_heartbeat_age_ns;
  out_.commands_limited = in.commands_limited;
  out_.setpoints_vetted = in.setpoints_vetted;
  out_.setpoints_clamped = in.setpoints_clamped;
  out_.setpoints_rejected = in.setpoints_rejected;
  out_.last_setpoint_clamp_motor_id = in.last_setpoint_clamp_motor_id;
  out_.last_setpoint_clamp_field = static_cast<std::uint8_t>(in.last_setpoint_clamp_field);
  out_.last_setpoint_clamp_requested = in.last_setpoint_clamp_requested;
  out_.last_setpoint_clamp_applied = in.last_setpoint_clamp_applied;
  fill_sequence(out_.motors, buf_, in.motors, in.motor_count, [](const auto& m, auto& o) {
    o.id = m.id;
    o.fault = m.fault;
    o.flags = m.flags;
    o.estimated_winding_temp_C = m.estimated_winding_temp_C;
  });
  return out_;
}

// ---------------------------------------------------------------------------------------------------------
LoopStatsConverter::LoopStatsConverter() {
  bind_sequence(out_.cycle_time_buckets, buf_.data(), buf_.size());
}
LoopStatsConverter::~LoopStatsConverter() = default;

namespace {
void copy_summary(focrt_msg_LatencySummary& o, const interfaces::LatencySummary& s) noexcept {
  o.count = s.count;
  o.p50_ns = s.p50_ns;
  o.p99_ns = s.p99_ns;
  o.p999_ns = s.p999_ns;
  o.max_ns = s.max_ns;
  o.mean_ns = s.mean_ns;
}
}  // namespace

const focrt_msg_LoopStats& LoopStatsConverter::convert(const interfaces::LoopStats& in,
                                                       std::int64_t dds_publish_time_ns) noexcept {
  char name[interfaces::kProcessNameCapacity + 1] = {};
  std::memcpy(name, in.process.data(), in.process.size());
  copy_bounded(out_.process, sizeof(out_.process), name);
  out_.pid = in.pid;
  out_.seq = in.seq;
  out_.publish_time_ns = in.publish_time_ns;
  out_.dds_publish_time_ns = dds_publish_time_ns;
  out_.period_ns = in.period_ns;
  out_.cycles = in.cycles;
  out_.overruns = in.overruns;
  out_.missed_periods = in.missed_periods;
  out_.deadline_misses = in.deadline_misses;
  out_.dropped_samples = in.dropped_samples;
  out_.realtime = in.realtime != 0;
  copy_summary(out_.wake_latency, in.wake_latency);
  copy_summary(out_.cycle_time, in.cycle_time);
  const std::size_t n = std::min(in.cycle_time_buckets.size(), buf_.size());
  std::copy_n(in.cycle_time_buckets.begin(), n, buf_.begin());
  out_.cycle_time_buckets._length = static_cast<std::uint32_t>(n);
  return out_;
}

// ---------------------------------------------------------------------------------------------------------
JointStateConverter::JointStateConverter(std::vector<JointMapping> joints, std::string frame_id)
    : joints_(std::move(joints)), frame_id_(std::move(frame_id)) {
  const std::size_t n = joints_.size();
  names_.reserve(n);
  for (const auto& j : joints_) names_.push_back(j.joint_name);
  name_ptrs_.resize(n);
  for (std::size_t i = 0; i < n; ++i) name_ptrs_[i] = names_[i].data();
  position_.assign(n, 0.0);
  velocity_.assign(n, 0.0);
  effort_.assign(n, 0.0);
  out_.header.frame_id = frame_id_.data();
  bind_sequence(out_.name, name_ptrs_.data(), n);
  bind_sequence(out_.position, position_.data(), n);
  bind_sequence(out_.velocity, velocity_.data(), n);
  bind_sequence(out_.effort, effort_.data(), n);
  out_.name._length = static_cast<std::uint32_t>(n);
  out_.position._length = static_cast<std::uint32_t>(n);
  out_.velocity._length = static_cast<std::uint32_t>(n);
  out_.effort._length = static_cast<std::uint32_t>(n);
}
JointStateConverter::~JointStateConverter() = default;

const sensor_msgs_msg_dds__JointState_& JointStateConverter::convert(
    const interfaces::MotorStates& in, std::int64_t realtime_minus_monotonic) noexcept {
  out_.header.stamp = to_ros_time(in.sample_time_ns + realtime_minus_monotonic);
  const std::uint32_t count = clamp_count(in.motor_count, in.motors.size());
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const JointMapping& map = joints_[j];
    position_[j] = kNaN;
    velocity_[j] = kNaN;
    effort_[j] = kNaN;
    for (std::uint32_t i = 0; i < count; ++i) {
      const auto& m = in.motors[i];
      if (m.id != map.motor_id) continue;
      position_[j] = m.position_rad;
      velocity_[j] = m.velocity_rad_s;
      effort_[j] = m.torque_Nm;
      break;
    }
  }
  return out_;
}

// ---------------------------------------------------------------------------------------------------------
const focrt_msg_FaultEvent* FaultDetector::on_motor_states(const interfaces::MotorStates& in,
                                                           std::int64_t now_ns) noexcept {
  const std::uint32_t count = clamp_count(in.motor_count, in.motors.size());
  for (std::uint32_t i = 0; i < count; ++i) {
    const auto& m = in.motors[i];
    const std::uint8_t before = last_fault_[m.id];
    last_fault_[m.id] = m.fault;
    if (m.fault == 0 || m.fault == before) continue;
    out_ = {};
    out_.seq = ++seq_;
    out_.time_ns = m.reply_time_ns != 0 ? m.reply_time_ns : in.sample_time_ns;
    out_.dds_publish_time_ns = now_ns;
    out_.source = 0;
    out_.motor_id = m.id;
    out_.fault_code = m.fault;
    out_.fault_reason = static_cast<std::uint8_t>(interfaces::FaultReason::kMotorFault);
    std::snprintf(out_.description, sizeof(out_.description), "motor %u reports fault code %u (mode %u)",
                  static_cast<unsigned>(m.id), static_cast<unsigned>(m.fault), static_cast<unsigned>(m.mode));
    return &out_;  // one event per call: the next motor's change is reported by the next sample's call
  }
  return nullptr;
}

const focrt_msg_FaultEvent* FaultDetector::on_supervisor_status(const interfaces::SupervisorStatus& in,
                                                                std::int64_t now_ns) noexcept {
  const auto reason = static_cast<std::uint8_t>(in.fault_reason);
  const bool changed = reason != last_reason_ || in.fault_time_ns != last_fault_time_ns_;
  last_reason_ = reason;
  last_fault_time_ns_ = in.fault_time_ns;
  if (reason == 0 || !changed) return nullptr;
  out_ = {};
  out_.seq = ++seq_;
  out_.time_ns = in.fault_time_ns;
  out_.dds_publish_time_ns = now_ns;
  out_.source = 1;
  out_.motor_id = in.faulted_motor_id;
  out_.fault_code = in.fault_code;
  out_.fault_reason = reason;
  out_.supervisor_state = static_cast<std::uint8_t>(in.state);
  std::snprintf(out_.description, sizeof(out_.description),
                "supervisor state %u, reason %u, motor %u, code %u", static_cast<unsigned>(in.state),
                static_cast<unsigned>(reason), static_cast<unsigned>(in.faulted_motor_id),
                static_cast<unsigned>(in.fault_code));
  return &out_;
}

}  // namespace focrt::telemetry
