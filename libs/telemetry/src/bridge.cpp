#include "focrt/telemetry/bridge.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "focrt/telemetry/endpoint.hpp"

namespace focrt::telemetry {

RateLimiter::RateLimiter(double rate_hz) noexcept
    : period_ns_(rate_hz > 0.0 ? static_cast<std::int64_t>(1e9 / rate_hz) : 0) {}

bool RateLimiter::admit(std::int64_t t_ns) noexcept {
  if (period_ns_ <= 0) return false;
  if (!started_) {
    started_ = true;
    last_ns_ = t_ns;
    credit_ns_ = 0;
    return true;  // the first sample opens the stream
  }
  // A credit (token bucket measured in ns): time since the previous sample accrues, one admitted sample
  // costs a period. Capped at 1.5 periods, so an idle gap buys at most one extra sample.
  credit_ns_ += std::max<std::int64_t>(0, t_ns - last_ns_);
  last_ns_ = t_ns;
  credit_ns_ = std::min(credit_ns_, period_ns_ + period_ns_ / 2);
  if (credit_ns_ < period_ns_ / 2) return false;
  credit_ns_ -= period_ns_;
  return true;
}

namespace {

constexpr std::size_t kMaxLoopStatsProcesses = 16;

template <class T>
bool make_writer(const Participant& p, TopicKind kind, const BridgeConfig& c, std::optional<Writer<T>>* out,
                 std::string* error) {
  *out = Writer<T>::create(p, dds_topic_name(kind, c.robot), qos_for(kind, c.state_depth), error);
  return out->has_value();
}

template <class T>
void publish(std::optional<Writer<T>>& w, const T& sample, TopicCounters& c) noexcept {
  if (w->write(sample) == Status::kOk) {
    ++c.published;
  } else {
    ++c.write_failures;
  }
}

// Counts a sample as received; one of another message layout version is counted as rejected (false).
template <class Msg>
bool accept_version(const Msg& s, TopicCounters& c) noexcept {
  ++c.received;
  if (s.version == Msg::kVersion) return true;
  ++c.rejected;
  return false;
}

// The rate limit's verdict on a sample of time `t_ns`; a sample it skips is counted as decimated.
bool admit(RateLimiter& rate, std::int64_t t_ns, TopicCounters& c) noexcept {
  if (rate.admit(t_ns)) return true;
  ++c.decimated;
  return false;
}

}  // namespace

struct Bridge::Impl {
  explicit Impl(const BridgeConfig& c, Participant p)
      : config(c),
        participant(std::move(p)),
        ms_conv(c.joints),
        js_conv(c.joints, c.frame_id),
        jc_conv(c.joints),
        ms_rate(c.motor_states_hz),
        js_rate(c.joints.empty() ? 0.0 : c.joint_states_hz),
        mc_rate(c.motor_commands_hz),
        jc_rate(c.joint_commands_hz),
        ss_rate(c.supervisor_status_hz) {}

  BridgeConfig config;
  Participant participant;
  std::optional<Writer<focrt_msg_MotorStates>> ms;
  std::optional<Writer<sensor_msgs_msg_dds__JointState_>> js;
  std::optional<Writer<focrt_msg_MotorCommands>> mc;
  std::optional<Writer<focrt_msg_JointCommands>> jc;
  std::optional<Writer<focrt_msg_SupervisorStatus>> ss;
  std::optional<Writer<focrt_msg_FaultEvent>> fe;
  std::optional<Writer<focrt_msg_LoopStats>> ls;
  std::optional<Reader<focrt_msg_Setpoints>> sp;

  MotorStatesConverter ms_conv;
  JointStateConverter js_conv;
  MotorCommandsConverter mc_conv;
  JointCommandsConverter jc_conv;
  SupervisorStatusConverter ss_conv;
  LoopStatsConverter ls_conv;
  FaultDetector faults;

  RateLimiter ms_rate, js_rate, mc_rate, jc_rate, ss_rate;
  struct ProcessRate {
    std::array<char, interfaces::kProcessNameCapacity> name{};
    RateLimiter rate;
    bool used = false;
  };
  std::array<ProcessRate, kMaxLoopStatsProcesses> ls_rates{};
  std::uint8_t last_state = 0xff;
  std::uint8_t last_reason = 0xff;
  std::int64_t realtime_offset_ns = realtime_minus_monotonic_ns();
  BridgeCounters counters;

  void fault_event(const focrt_msg_FaultEvent* ev) noexcept {
    if (ev == nullptr) return;
    ++counters.faults.received;
    publish(fe, *ev, counters.faults);
  }
};

std::unique_ptr<Bridge> Bridge::create(const BridgeConfig& c, std::string* error) {
  auto participant = Participant::create(c.dds, error);
  if (!participant) return nullptr;
  auto impl = std::make_unique<Impl>(c, std::move(*participant));
  const Participant& p = impl->participant;
  if (!make_writer(p, TopicKind::kMotorStates, c, &impl->ms, error) ||
      !make_writer(p, TopicKind::kJointState, c, &impl->js, error) ||
      !make_writer(p, TopicKind::kMotorCommands, c, &impl->mc, error) ||
      !make_writer(p, TopicKind::kJointCommands, c, &impl->jc, error) ||
      !make_writer(p, TopicKind::kSupervisorStatus, c, &impl->ss, error) ||
      !make_writer(p, TopicKind::kFaultEvent, c, &impl->fe, error) ||
      !make_writer(p, TopicKind::kLoopStats, c, &impl->ls, error)) {
    return nullptr;
  }
  if (c.setpoints_enabled) {
    impl->sp = Reader<focrt_msg_Setpoints>::create(p, dds_topic_name(TopicKind::kSetpoints, c.robot),
                                                   qos_for(TopicKind::kSetpoints), error);
    if (!impl->sp) return nullptr;
  }
  return std::unique_ptr<Bridge>(new Bridge(std::move(impl)));
}

Bridge::Bridge(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
Bridge::~Bridge() = default;

void Bridge::on_motor_states(const interfaces::MotorStates& s, std::int64_t now_ns) noexcept {
  Impl& b = *impl_;
  // One sample feeds both topics: both count it, and both reject it.
  const bool accepted = accept_version(s, b.counters.motor_states);
  accept_version(s, b.counters.joint_states);
  if (!accepted) return;
  b.fault_event(b.faults.on_motor_states(s, now_ns));
  if (admit(b.ms_rate, s.sample_time_ns, b.counters.motor_states)) {
    publish(b.ms, b.ms_conv.convert(s, now_ns), b.counters.motor_states);
  }
  if (admit(b.js_rate, s.sample_time_ns, b.counters.joint_states)) {
    publish(b.js, b.js_conv.convert(s, b.realtime_offset_ns), b.counters.joint_states);
  }
}

void Bridge::on_motor_commands(const interfaces::MotorCommands& s, std::int64_t now_ns) noexcept {
  Impl& b = *impl_;
  if (!accept_version(s, b.counters.motor_commands)) return;
  // Rate by the cycle the command belongs to, not by when it was published: publish times bunch up
  // when a process catches up, cycle times do not.
  if (!admit(b.mc_rate, s.source_sample_time_ns, b.counters.motor_commands)) return;
  publish(b.mc, b.mc_conv.convert(s, now_ns), b.counters.motor_commands);
}

void Bridge::on_joint_commands(const interfaces::JointCommands& s, std::int64_t now_ns) noexcept {
  Impl& b = *impl_;
  if (!accept_version(s, b.counters.joint_commands)) return;
  if (!admit(b.jc_rate, s.source_sample_time_ns, b.counters.joint_commands)) return;
  publish(b.jc, b.jc_conv.convert(s, now_ns), b.counters.joint_commands);
}

void Bridge::on_supervisor_status(const interfaces::SupervisorStatus& s, std::int64_t now_ns) noexcept {
  Impl& b = *impl_;
  if (!accept_version(s, b.counters.supervisor_status)) return;
  b.fault_event(b.faults.on_supervisor_status(s, now_ns));
  const auto state = static_cast<std::uint8_t>(s.state);
  const auto reason = static_cast<std::uint8_t>(s.fault_reason);
  // A transition is never decimated away: a subscriber must see the supervisor go to fault.
  const bool changed = state != b.last_state || reason != b.last_reason;
  b.last_state = state;
  b.last_reason = reason;
  const bool due = b.ss_rate.admit(s.publish_time_ns);
  if (!changed && !due) {
    ++b.counters.supervisor_status.decimated;
    return;
  }
  publish(b.ss, b.ss_conv.convert(s, now_ns), b.counters.supervisor_status);
}

void Bridge::on_loop_stats(const interfaces::LoopStats& s, std::int64_t now_ns) noexcept {
  Impl& b = *impl_;
  if (!accept_version(s, b.counters.loop_stats)) return;
  Impl::ProcessRate* slot = nullptr;
  for (auto& r : b.ls_rates) {
    if (r.used && r.name == s.process) {
      slot = &r;
      break;
    }
    if (!r.used) {
      r.used = true;
      r.name = s.process;
      r.rate = RateLimiter(b.config.loop_stats_hz);
      slot = &r;
      break;
    }
  }
  // More processes than slots: share the last slot's limit rather than drop them.
  if (slot == nullptr) slot = &b.ls_rates.back();
  if (!admit(slot->rate, s.publish_time_ns, b.counters.loop_stats)) return;
  publish(b.ls, b.ls_conv.convert(s, now_ns), b.counters.loop_stats);
}

int Bridge::take_setpoints(const std::function<void(const focrt_msg_Setpoints&)>& fn) {
  Impl& b = *impl_;
  if (!b.sp) return 0;
  int total = 0;
  for (;;) {
    const int n = b.sp->take_each([&](const focrt_msg_Setpoints& s, const dds_sample_info_t&) {
      ++b.counters.setpoints.received;
      fn(s);
    });
    if (n <= 0) break;
    total += n;
  }
  return total;
}

bool Bridge::setpoints_enabled() const noexcept {
  return impl_->sp.has_value();
}
const BridgeCounters& Bridge::counters() const noexcept {
  return impl_->counters;
}
std::uint32_t Bridge::subscribers(TopicKind kind) const noexcept {
  const Impl& b = *impl_;
  switch (kind) {
    case TopicKind::kMotorStates:
      return b.ms->matched_readers();
    case TopicKind::kJointState:
      return b.js->matched_readers();
    case TopicKind::kMotorCommands:
      return b.mc->matched_readers();
    case TopicKind::kJointCommands:
      return b.jc->matched_readers();
    case TopicKind::kSupervisorStatus:
      return b.ss->matched_readers();
    case TopicKind::kFaultEvent:
      return b.fe->matched_readers();
    case TopicKind::kLoopStats:
      return b.ls->matched_readers();
    case TopicKind::kSetpoints:
      return 0;
  }
  return 0;
}

}  // namespace focrt::telemetry
