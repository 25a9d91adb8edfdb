// CAN / CAN-FD frame, error frame and bus state as focrt's host stack sees them, independent of the backend
// (SocketCAN or the simulated bus). A Frame only ever holds a length the wire can carry (0-8 for classic
// CAN, 0-8/12/16/20/24/32/48/64 for CAN-FD); this header must never depend on an OS header, so the types
// can travel through shared memory and logs unchanged.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace focrt::can {

inline constexpr std::size_t kMaxClassicLen = 8;
inline constexpr std::size_t kMaxFdLen = 64;
inline constexpr std::uint32_t kMaxStandardId = 0x7ff;
inline constexpr std::uint32_t kMaxExtendedId = 0x1fffffff;

struct Frame {
  std::uint32_t id = 0;   // 11-bit (standard) or 29-bit (extended) identifier, no flag bits
  bool extended = false;  // IDE: 29-bit identifier
  bool fd = false;        // FDF: CAN-FD frame format
  bool brs = false;       // bit-rate switch: data phase at the data bit rate (FD only)
  bool esi = false;       // error-state indicator of the transmitter (FD only)
  std::uint8_t len = 0;   // payload bytes: a valid classic or FD length
  std::array<std::uint8_t, kMaxFdLen> data{};

  [[nodiscard]] std::span<const std::uint8_t> payload() const { return {data.data(), len}; }
  friend bool operator==(const Frame& a, const Frame& b);
};

// Error classes, bit-compatible with the kernel's CAN_ERR_* classes in the identifier of an error frame
// (linux/can/error.h), so a SocketCAN error frame converts without a table.
namespace error_class {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;
inline constexpr std::uint32_t kProtocol = 0x008;
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
inline constexpr std::uint32_t kCounters = 0x200;
inline constexpr std::uint32_t kAll = 0x3ff;
}  // namespace error_class

// Controller status bits of error-frame data[1] (kernel CAN_ERR_CRTL_*).
namespace controller_status {
inline constexpr std::uint8_t kRxOverflow = 0x01;
inline constexpr std::uint8_t kTxOverflow = 0x02;
inline constexpr std::uint8_t kRxWarning = 0x04;
inline constexpr std::uint8_t kTxWarning = 0x08;
inline constexpr std::uint8_t kRxPassive = 0x10;
inline constexpr std::uint8_t kTxPassive = 0x20;
inline constexpr std::uint8_t kActive = 0x40;
}  // namespace controller_status

// An error frame: the classes that occurred plus the 8 detail bytes (data[1] controller status,
// data[2..3] protocol violation, data[6]/data[7] tx/rx error counters when kCounters is set).
struct ErrorFrame {
  std::uint32_t classes = 0;
  std::array<std::uint8_t, 8> data{};
  friend bool operator==(const ErrorFrame&, const ErrorFrame&) = default;
};

enum class BusState : std::uint8_t { kErrorActive, kErrorPassive, kBusOff };

// The state a controller is in after it reported `error` while in `state`.
[[nodiscard]] BusState next_bus_state(BusState state, const ErrorFrame& error);

// Lengths the wire can carry.
[[nodiscard]] constexpr bool is_fd_length(std::size_t len) {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}
// Smallest CAN-FD length >= len, or nullopt above 64.
[[nodiscard]] std::optional<std::uint8_t> round_up_fd_length(std::size_t len);
// DLC code (0-15) of a valid length, and back.
[[nodiscard]] std::uint8_t length_to_dlc(std::uint8_t len);
[[nodiscard]] std::uint8_t dlc_to_length(std::uint8_t dlc);

// Identifier in range for its format, length valid for the format, BRS/ESI only on FD frames.
[[nodiscard]] bool is_valid(const Frame& frame);

}  // namespace focrt::can
