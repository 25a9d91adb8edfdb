#include "focrt/can/frame.hpp"

#include <algorithm>

#include "focrt/can/bus.hpp"

namespace focrt::can {
namespace {
constexpr std::array<std::uint8_t, 16> kDlcLength{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
}  // namespace

bool operator==(const Frame& a, const Frame& b) {
  return a.id == b.id && a.extended == b.extended && a.fd == b.fd && a.brs == b.brs && a.esi == b.esi &&
         a.len == b.len &&
         std::equal(a.data.begin(), a.data.begin() + std::min<std::size_t>(a.len, kMaxFdLen), b.data.begin());
}

std::optional<std::uint8_t> round_up_fd_length(std::size_t len) {
  for (std::uint8_t l : kDlcLength) {
    if (l >= len) return l;
  }
  return std::nullopt;
}

std::uint8_t length_to_dlc(std::uint8_t len) {
  for (std::uint8_t dlc = 0; dlc < kDlcLength.size(); ++dlc) {
    if (kDlcLength[dlc] >= len) return dlc;
  }
  return 15;
}

std::uint8_t dlc_to_length(std::uint8_t dlc) {
  return kDlcLength[dlc & 0x0f];
}

bool is_valid(const Frame& frame) {
  const std::uint32_t max_id = frame.extended ? kMaxExtendedId : kMaxStandardId;
  if (frame.id > max_id) return false;
  if (frame.fd) return is_fd_length(frame.len);
  return frame.len <= kMaxClassicLen && !frame.brs && !frame.esi;
}

BusState next_bus_state(BusState state, const ErrorFrame& error) {
  if (error.classes & error_class::kBusOff) return BusState::kBusOff;
  if (error.classes & error_class::kRestarted) return BusState::kErrorActive;
  // Only a restart leaves bus-off; later status reports of a stopped controller do not.
  if (state == BusState::kBusOff) return state;
  if (error.classes & error_class::kController) {
    const std::uint8_t status = error.data[1];
    if (status & (controller_status::kRxPassive | controller_status::kTxPassive))
      return BusState::kErrorPassive;
    if (status & controller_status::kActive) return BusState::kErrorActive;
  }
  return state;
}

void note_error_frame(const ErrorFrame& error, BusState& state, BusCounters& counters) {
  ++counters.rx_error_frames;
  const BusState before = state;
  state = next_bus_state(state, error);
  if (state == BusState::kBusOff && before != BusState::kBusOff) ++counters.bus_off_events;
}

std::string_view to_string(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kTimeout:
      return "timeout";
    case Status::kBufferFull:
      return "transmit buffer full";
    case Status::kBusOff:
      return "bus-off";
    case Status::kInvalidFrame:
      return "invalid frame";
    case Status::kFdDisabled:
      return "CAN-FD not enabled";
    case Status::kLostSlot:
      return "slot reclaimed before commit";
    case Status::kIoError:
      return "I/O error";
  }
  return "unknown";
}

bool matches(const Filter& filter, const Frame& frame) {
  if (filter.match_format && filter.extended != frame.extended) return false;
  return (frame.id & filter.mask) == (filter.id & filter.mask);
}

bool matches_any(std::span<const Filter> filters, const Frame& frame) {
  return std::any_of(filters.begin(), filters.end(), [&](const Filter& f) { return matches(f, frame); });
}

}  // namespace focrt::can
