#include "focrt/transport/cycle.hpp"

#include <algorithm>
#include <chrono>
#include <string>

#include "focrt/protocol/can_id.hpp"
#include "focrt/protocol/diagnostic.hpp"
#include "focrt/protocol/frame_parser.hpp"
#include "focrt/rt/clock.hpp"

namespace focrt::transport {

using interfaces::DiagnosticResult;

rt::Result<TransportCycle> TransportCycle::create(std::vector<TransportMotor> motors,
                                                  std::vector<can::Bus*> buses,
                                                  const TransportOptions& options) {
  using R = rt::Result<TransportCycle>;
  if (motors.empty()) return R::failure("transport: no motors");
  if (motors.size() > interfaces::kMaxMotors) {
    return R::failure("transport: " + std::to_string(motors.size()) + " motors, at most " +
                      std::to_string(interfaces::kMaxMotors));
  }
  if (options.period_ns <= 0) return R::failure("transport: the period must be positive");
  if (options.stale_after_misses == 0) return R::failure("transport: stale_after_misses must be >= 1");
  TransportCycle t;
  t.index_of_id_.fill(-1);
  for (std::size_t i = 0; i < motors.size(); ++i) {
    const TransportMotor& m = motors[i];
    const std::string who = "transport: motor " + std::to_string(m.id);
    if (m.id < 1 || m.id > 126) return R::failure(who + ": id must be 1..126");
    if (m.id == options.host_id) return R::failure(who + ": id equals the host id");
    if (t.index_of_id_[m.id] >= 0) return R::failure(who + ": duplicate id");
    if (m.bus >= buses.size() || buses[m.bus] == nullptr) return R::failure(who + ": no such bus");
    if (!(m.mapping.gear_ratio > 0.0)) return R::failure(who + ": gear ratio must be > 0");
    if (m.mapping.direction != 1 && m.mapping.direction != -1)
      return R::failure(who + ": direction must be ±1");
    t.index_of_id_[m.id] = static_cast<std::int16_t>(i);
  }
  // Only frames addressed to the host (replies), in either frame format.
  const can::Filter to_host{options.host_id, 0x7f, false, false};
  for (can::Bus* b : buses) {
    if (b == nullptr) continue;
    if (b->set_filters(std::span<const can::Filter>(&to_host, 1)) != can::Status::kOk) {
      return R::failure("transport: cannot set the bus receive filter");
    }
  }
  t.motors_ = std::move(motors);
  t.buses_ = std::move(buses);
  t.options_ = options;
  t.outstanding_per_bus_.assign(t.buses_.size(), 0);
  t.answered_.assign(t.motors_.size(), 0);
  t.states_.assign(t.motors_.size(), interfaces::MotorState{});
  for (std::size_t i = 0; i < t.motors_.size(); ++i) {
    t.states_[i].id = t.motors_[i].id;
    t.states_[i].stale = 1;
  }
  return t;
}

std::int64_t TransportCycle::now() const noexcept {
  return rt::now_ns();
}

void TransportCycle::offer_commands(const interfaces::MotorCommands& commands) noexcept {
  if (commands.version != interfaces::MotorCommands::kVersion) return;
  if (commands_unsent_ || commands.seq != commands_.seq ||
      commands.publish_time_ns != commands_.publish_time_ns) {
    commands_ = commands;
    commands_unsent_ = true;
  }
}

bool TransportCycle::send(std::size_t bus, const can::Frame& f) noexcept {
  if (buses_[bus]->send(f) != can::Status::kOk) {
    ++counters_.send_failures;
    return false;
  }
  ++counters_.frames_sent;
  return true;
}

void TransportCycle::drain(std::size_t bus) noexcept {
  can::Received r;
  while (buses_[bus]->receive(r, std::chrono::nanoseconds(0)) == can::Status::kOk) handle(r);
}

void TransportCycle::begin_cycle(std::int64_t now_ns) noexcept {
  collecting_ = false;
  for (std::size_t b = 0; b < buses_.size(); ++b) drain(b);
  sample_time_ns_ = now_ns;
  const bool fresh = commands_unsent_ && now_ns - commands_.publish_time_ns <= options_.command_max_age_ns;
  if (commands_unsent_ && !fresh) ++counters_.commands_too_old;
  commands_unsent_ = false;  // a sample is sent at most once, fresh or not
  std::fill(outstanding_per_bus_.begin(), outstanding_per_bus_.end(), 0u);
  std::fill(answered_.begin(), answered_.end(), std::uint8_t{0});
  collecting_ = true;
  for (std::size_t i = 0; i < motors_.size(); ++i) {
    const TransportMotor& m = motors_[i];
    const interfaces::MotorCommand* cmd = nullptr;
    if (fresh) {
      const std::uint32_t n = std::min<std::uint32_t>(commands_.motor_count, interfaces::kMaxMotors);
      for (std::uint32_t k = 0; k < n; ++k) {
        if (commands_.motors[k].id == m.id) {
          cmd = &commands_.motors[k];
          break;
        }
      }
    }
    can::Frame f;
    const bool with_command = build_cycle_frame(cmd, m.mapping, options_.host_id, m.id, options_.wire, f);
    if (cmd != nullptr && !with_command) ++counters_.commands_rejected;
    if (cmd != nullptr && with_command) {
      ++counters_.command_frames;
    } else {
      ++counters_.query_only_frames;
    }
    if (send(m.bus, f)) ++outstanding_per_bus_[m.bus];
  }
}

void TransportCycle::handle(const can::Received& r) noexcept {
  if (r.is_error) {
    ++counters_.error_frames;
    return;
  }
  const std::uint8_t source = protocol::parse_can_id(r.frame.id).source;
  const std::int16_t idx = index_of_id_[source & 0x7f];
  if (idx < 0) {
    ++counters_.unknown_source_frames;
    return;
  }
  protocol::ParsedFrame parsed;
  if (!parsed.parse(r.frame.payload()).ok()) {
    ++counters_.malformed_frames;
    return;
  }
  if (const auto bytes = protocol::diagnostic_reply_bytes(parsed, protocol::kDiagnosticChannel)) {
    if (diag_.active() && diag_waiting_ && diag_.motor_id() == source) {
      diag_.on_answer(*bytes);
      diag_waiting_ = false;
      diag_answered_ = true;
    } else {
      ++counters_.late_frames;
    }
    return;
  }
  const auto i = static_cast<std::size_t>(idx);
  if (!collecting_ || answered_[i]) {
    ++counters_.late_frames;
    return;
  }
  if (!apply_reply(r.frame.payload(), motors_[i].mapping, states_[i])) {
    ++counters_.malformed_frames;
    return;
  }
  states_[i].reply_time_ns = r.rx_time_ns;
  answered_[i] = 1;
  ++counters_.replies;
  const std::size_t b = motors_[i].bus;
  if (outstanding_per_bus_[b] > 0) --outstanding_per_bus_[b];
}

bool TransportCycle::collect_replies(std::int64_t deadline_ns) noexcept {
  can::Received r;
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    while (outstanding_per_bus_[b] > 0) {
      const std::int64_t remaining = deadline_ns - now();
      if (remaining <= 0) break;
      if (buses_[b]->receive(r, std::chrono::nanoseconds(remaining)) != can::Status::kOk) break;
      handle(r);
    }
  }
  // Whatever has already arrived on any bus still counts for this cycle.
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    if (outstanding_per_bus_[b] > 0) drain(b);
  }
  for (const std::uint32_t n : outstanding_per_bus_) {
    if (n > 0) return false;
  }
  return true;
}

void TransportCycle::finish_cycle(interfaces::MotorStates& out, std::int64_t publish_ns) noexcept {
  collecting_ = false;
  out.version = interfaces::MotorStates::kVersion;
  out.motor_count = static_cast<std::uint32_t>(motors_.size());
  out.seq = cycle_;
  out.sample_time_ns = sample_time_ns_;
  out.publish_time_ns = publish_ns;
  for (std::size_t i = 0; i < motors_.size(); ++i) {
    interfaces::MotorState& s = states_[i];
    if (answered_[i]) {
      s.consecutive_missed_replies = 0;
    } else {
      ++s.consecutive_missed_replies;
      ++counters_.missed_replies;
    }
    s.stale = s.consecutive_missed_replies >= options_.stale_after_misses ? 1 : 0;
    out.motors[i] = s;
  }
  for (std::size_t i = motors_.size(); i < out.motors.size(); ++i) out.motors[i] = interfaces::MotorState{};
  ++cycle_;
  ++counters_.cycles;
}

bool TransportCycle::start_diagnostic(const interfaces::DiagnosticRequest& request,
                                      std::int64_t now_ns) noexcept {
  if (diagnostic_active()) return false;
  ++counters_.diagnostic_requests;
  diag_reply_ = interfaces::DiagnosticReply{};
  const std::int16_t idx = request.motor_id < 128 ? index_of_id_[request.motor_id] : std::int16_t{-1};
  DiagnosticResult r = idx < 0 ? DiagnosticResult::kUnknownMotor : diag_.start(request);
  if (r != DiagnosticResult::kOk) {
    diag_reply_.motor_id = request.motor_id;
    diag_reply_.seq = request.seq;
    diag_reply_.request_publish_time_ns = request.publish_time_ns;
    diag_reply_.result = r;
    diag_reply_.ok = 0;
    diag_done_ = true;
    return true;
  }
  diag_started_ns_ = now_ns;
  diag_timeout_ns_ = request.timeout_s > 0.0 ? static_cast<std::int64_t>(request.timeout_s * 1e9)
                                             : options_.diagnostic_timeout_ns;
  diag_waiting_ = false;
  diag_answered_ = false;
  return true;
}

bool TransportCycle::diagnostic_step(std::int64_t now_ns, std::int64_t until_ns) noexcept {
  if (diag_done_) return true;
  if (!diag_.active()) return false;
  if (now_ns - diag_started_ns_ > diag_timeout_ns_) {
    ++counters_.diagnostic_timeouts;
    diag_.finish(diag_reply_, DiagnosticResult::kTimeout);
    diag_waiting_ = false;
    diag_done_ = true;
    return true;
  }
  const std::size_t bus = motors_[static_cast<std::size_t>(index_of_id_[diag_.motor_id()])].bus;
  if (diag_waiting_ && now_ns - diag_sent_ns_ > options_.diagnostic_frame_timeout_ns) diag_waiting_ = false;
  if (!diag_waiting_) {
    protocol::FrameWriter w;
    if (!diag_.next_frame(w)) {
      diag_.finish(diag_reply_, DiagnosticResult::kBadRequest);
      diag_done_ = true;
      return true;
    }
    const auto payload = w.finish();
    can::Frame f;
    f.id = request_can_id(options_.host_id, diag_.motor_id());
    f.extended = protocol::needs_extended_frame(f.id);
    f.fd = true;
    f.brs = true;
    f.len = static_cast<std::uint8_t>(payload.size());
    std::copy(payload.begin(), payload.end(), f.data.begin());
    if (!send(bus, f)) {
      diag_.finish(diag_reply_, DiagnosticResult::kBusError);
      diag_done_ = true;
      return true;
    }
    ++counters_.diagnostic_frames;
    diag_waiting_ = true;
    diag_answered_ = false;
    diag_sent_ns_ = now_ns;
  }
  can::Received r;
  while (diag_waiting_) {
    const std::int64_t remaining = until_ns - now();
    if (remaining <= 0) break;
    if (buses_[bus]->receive(r, std::chrono::nanoseconds(remaining)) != can::Status::kOk) break;
    handle(r);
  }
  if (diag_answered_) {
    diag_answered_ = false;
    if (diag_.complete()) {
      diag_.finish(diag_reply_);
      diag_done_ = true;
      return true;
    }
  }
  return false;
}

bool TransportCycle::take_diagnostic_reply(interfaces::DiagnosticReply& out) noexcept {
  if (!diag_done_) return false;
  out = diag_reply_;
  diag_done_ = false;
  return true;
}

std::size_t TransportCycle::send_stop_all() noexcept {
  std::size_t n = 0;
  for (const TransportMotor& m : motors_) {
    can::Frame f;
    build_stop_frame(options_.host_id, m.id, f);
    if (send(m.bus, f)) ++n;
  }
  return n;
}

}  // namespace focrt::transport
