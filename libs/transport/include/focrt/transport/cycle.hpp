// TransportCycle: the per-cycle logic of focrt-can-transport, independent of iceoryx so tests drive it with
// in-process buses and simulated controllers. One cycle:
//   begin_cycle(t0)        drain frames that arrived after the previous deadline (counted late), then send
//                          per motor ONE frame: the newest vetted command — only if it is a MotorCommands
//                          sample not sent before and younger than command_max_age_ns — plus the query,
//                          reply requested. Otherwise the frame is query-only: the transport never repeats
//                          or invents a command, so a dead supervisor lets every firmware watchdog expire.
//   collect_replies(dl)    receive until every motor answered or the deadline; replies become MotorStates
//                          in joint units (units.hpp).
//   finish_cycle(out)      one MotorStates: seq = cycle number, sample time = t0; a motor without a reply
//                          this cycle keeps its last values, counts consecutive misses, and is flagged
//                          stale after `stale_after_misses` of them.
//   diagnostic_step()      between cycles: one tunnel round trip of the active DiagnosticRequest.
// All of it is RT after create(): no allocation, no locks, no syscalls beyond the buses'.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "focrt/can/bus.hpp"
#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/rt/status.hpp"
#include "focrt/transport/diagnostic_exchange.hpp"
#include "focrt/transport/frames.hpp"
#include "focrt/transport/units.hpp"

namespace focrt::transport {

struct TransportMotor {
  std::uint8_t id = 0;   // CAN id 1..126
  std::size_t bus = 0;   // index into the bus list
  JointMapping mapping;  // deployment direction and gear ratio
};

struct TransportOptions {
  std::int64_t period_ns = 1'000'000;
  std::uint32_t stale_after_misses = 1;  // MotorState.stale once this many replies in a row are missing
  std::int64_t command_max_age_ns = 2'000'000;  // an unsent MotorCommands sample older than this is dropped
  std::uint8_t host_id = 0;                     // source id of the transport's frames
  std::int64_t diagnostic_timeout_ns = 250'000'000;       // when the request gives none
  std::int64_t diagnostic_frame_timeout_ns = 20'000'000;  // one tunnel frame unanswered this long: next frame
  WireFormat wire = compact_wire_format();
};

struct TransportCounters {
  std::uint64_t cycles = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t command_frames = 0;     // frames that carried a command
  std::uint64_t query_only_frames = 0;  // frames without a command (none fresh, or none for this motor)
  std::uint64_t commands_too_old = 0;   // MotorCommands samples dropped for age
  std::uint64_t commands_rejected = 0;  // commands with a mode the transport does not send
  std::uint64_t replies = 0;
  std::uint64_t missed_replies = 0;  // motor-cycles without a reply by the deadline
  std::uint64_t late_frames = 0;     // replies that arrived after their cycle's deadline
  std::uint64_t malformed_frames = 0;
  std::uint64_t unknown_source_frames = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t diagnostic_requests = 0;
  std::uint64_t diagnostic_frames = 0;
  std::uint64_t diagnostic_timeouts = 0;
};

// The reply deadline of a cycle released at release_ns whose queries left at sent_ns: the reply budget counts
// from the send (a late wake-up still gets all of it), but the collection never runs past
// release + latest_after_release_ns, so the cycle ends before the next release.
[[nodiscard]] constexpr std::int64_t reply_deadline_ns(std::int64_t release_ns, std::int64_t sent_ns,
                                                       std::int64_t budget_ns,
                                                       std::int64_t latest_after_release_ns) {
  const std::int64_t from_send = sent_ns + budget_ns;
  const std::int64_t latest = release_ns + latest_after_release_ns;
  return from_send < latest ? from_send : latest;
}

class TransportCycle {
 public:
  // Validates the motor list (ids 1..126, unique, bus index in range, gear > 0, direction ±1), sets each
  // bus's receive filter to frames addressed to host_id, and allocates everything the loop needs.
  static rt::Result<TransportCycle> create(std::vector<TransportMotor> motors, std::vector<can::Bus*> buses,
                                           const TransportOptions& options);

  // RT: the newest MotorCommands sample from the supervisor (the only command source).
  void offer_commands(const interfaces::MotorCommands& commands) noexcept;
  // RT: see the header comment. now_ns becomes the cycle's sample time.
  void begin_cycle(std::int64_t now_ns) noexcept;
  // RT: returns true when every motor answered before deadline_ns.
  bool collect_replies(std::int64_t deadline_ns) noexcept;
  // RT: fills the cycle's MotorStates (publish_time_ns = publish_ns).
  void finish_cycle(interfaces::MotorStates& out, std::int64_t publish_ns) noexcept;

  // RT: accepts a diagnostic request when none is active (false: busy, keep it queued). A request that
  // cannot run (unknown motor, bad text) completes at once with that result.
  bool start_diagnostic(const interfaces::DiagnosticRequest& request, std::int64_t now_ns) noexcept;
  [[nodiscard]] bool diagnostic_active() const noexcept { return diag_.active() || diag_done_; }
  // RT: one tunnel round trip, waiting for the answer until until_ns. True when a reply is ready: copy it
  // with take_diagnostic_reply().
  bool diagnostic_step(std::int64_t now_ns, std::int64_t until_ns) noexcept;
  bool take_diagnostic_reply(interfaces::DiagnosticReply& out) noexcept;

  // Shutdown: one stop frame to every motor. Returns how many were sent.
  std::size_t send_stop_all() noexcept;

  [[nodiscard]] const TransportCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint64_t cycle() const noexcept { return cycle_; }
  [[nodiscard]] std::size_t motor_count() const noexcept { return motors_.size(); }
  [[nodiscard]] const TransportOptions& options() const noexcept { return options_; }

 private:
  TransportCycle() = default;
  void handle(const can::Received& r) noexcept;
  void drain(std::size_t bus) noexcept;
  bool send(std::size_t bus, const can::Frame& f) noexcept;
  std::int64_t now() const noexcept;

  std::vector<TransportMotor> motors_;
  std::vector<can::Bus*> buses_;
  TransportOptions options_;
  std::array<std::int16_t, 128> index_of_id_{};  // -1 = not ours
  std::vector<std::uint32_t> outstanding_per_bus_;
  std::vector<std::uint8_t> answered_;
  std::vector<interfaces::MotorState> states_;

  interfaces::MotorCommands commands_{};
  bool commands_unsent_ = false;
  std::uint64_t cycle_ = 0;
  std::int64_t sample_time_ns_ = 0;
  bool collecting_ = false;
  TransportCounters counters_{};

  DiagnosticExchange diag_;
  bool diag_waiting_ = false;
  bool diag_answered_ = false;
  bool diag_done_ = false;
  std::int64_t diag_started_ns_ = 0;
  std::int64_t diag_sent_ns_ = 0;
  std::int64_t diag_timeout_ns_ = 0;
  interfaces::DiagnosticReply diag_reply_{};
};

}  // namespace focrt::transport
