// The one CAN bus interface of the host stack. Backends (SocketCAN, the shared-memory SimBus) implement it
// with SocketCAN semantics: per-endpoint id/mask filters, an endpoint never receives its own frames unless
// it asks, error frames only for the classes it subscribed to, and receive overflow counted, never silent.
// Nothing here throws; every call that can fail returns a Status marked [[nodiscard]].
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string_view>

#include "focrt/can/frame.hpp"

namespace focrt::can {

enum class Status : std::uint8_t {
  kOk,
  kTimeout,       // receive: nothing arrived before the timeout
  kBufferFull,    // send: the transmit queue stayed full through every bounded retry
  kBusOff,        // send: the controller is bus-off
  kInvalidFrame,  // identifier / length / flags not valid for the frame's format
  kFdDisabled,    // an FD frame on a bus (or interface MTU) without CAN-FD
  kLostSlot,      // simulated bus: this sender stalled past the commit bound and its slot was reclaimed
  kIoError,       // an unexpected OS error
};
[[nodiscard]] std::string_view to_string(Status status);

// Accept a frame when (frame_id & mask) == (id & mask) and, if match_format, the frame's format (standard
// or extended) equals `extended` — SocketCAN's CAN_RAW_FILTER with CAN_EFF_FLAG in the mask.
struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
  bool match_format = true;
};
[[nodiscard]] bool matches(const Filter& filter, const Frame& frame);
// Any filter of the list accepts (SocketCAN: an empty list accepts nothing).
[[nodiscard]] bool matches_any(std::span<const Filter> filters, const Frame& frame);

struct Received {
  bool is_error = false;  // true: `error` holds an error frame, `frame` is unspecified
  bool own = false;       // this endpoint sent it (only with receive_own on)
  Frame frame;
  ErrorFrame error;
  std::int64_t rx_time_ns = 0;  // CLOCK_MONOTONIC when receive() returned it
  std::int64_t bus_arrival_ns =
      0;  // SimBus: earliest arrival on a real bus at the configured bit rates; 0 otherwise
};

struct BusCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;         // delivered data frames
  std::uint64_t rx_error_frames = 0;   // error frames seen (delivered or only used for the bus state)
  std::uint64_t rx_overflow = 0;       // frames lost because this receiver fell behind (counted, not silent)
  std::uint64_t rx_stale_skipped = 0;  // SimBus: slots skipped because their producer never committed them
  std::uint64_t tx_buffer_full = 0;    // sends that met a full transmit queue (ENOBUFS) at least once
  std::uint64_t tx_retries = 0;        // bounded retries after ENOBUFS
  std::uint64_t tx_dropped = 0;        // sends abandoned after the last retry
  std::uint64_t bus_off_events = 0;
};

// What a backend does with every error frame it receives, whatever its error mask: counts it, moves `state`
// on (next_bus_state) and counts an entry into bus-off.
void note_error_frame(const ErrorFrame& error, BusState& state, BusCounters& counters);

class Bus {
 public:
  virtual ~Bus() = default;
  Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // RT: one frame onto the bus; never blocks longer than the backend's bounded retry.
  [[nodiscard]] virtual Status send(const Frame& frame) = 0;
  // RT: the next accepted frame or subscribed error frame, waiting (not polling) at most `timeout`.
  [[nodiscard]] virtual Status receive(Received& out, std::chrono::nanoseconds timeout) = 0;
  [[nodiscard]] virtual Status set_filters(std::span<const Filter> filters) = 0;
  [[nodiscard]] virtual Status set_receive_own(bool enabled) = 0;
  // Which error classes receive() delivers; the bus state is tracked whatever the mask.
  [[nodiscard]] virtual Status set_error_mask(std::uint32_t classes) = 0;
  // Put an error frame on the bus as a controller would report it (SimBus; SocketCAN on vcan), so the
  // error handling of every receiver can be exercised.
  [[nodiscard]] virtual Status send_error(const ErrorFrame& error) = 0;
  [[nodiscard]] virtual BusState bus_state() const = 0;
  [[nodiscard]] virtual BusCounters counters() const = 0;
  [[nodiscard]] virtual bool fd_enabled() const = 0;
};

}  // namespace focrt::can
