// CAN identifier layout of the moteus protocol and CAN-FD payload lengths. The ID carries destination (low
// byte, 7-bit servo id), source (bits 8..14), the reply-requested flag (bit 15) and an optional 13-bit prefix
// (bits 16..28). This unit only packs and unpacks numbers; it must never decide whether a frame is for us
// beyond comparing ids, and it knows nothing about sockets.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace focrt::protocol {

inline constexpr std::uint8_t kBroadcastId = 0x7f;
inline constexpr std::uint32_t kReplyRequestedBit = 0x8000u;
inline constexpr std::uint32_t kMaxPrefix = 0x1fffu;        // 13 bits
inline constexpr std::uint32_t kMaxStandardCanId = 0x7ffu;  // 11-bit identifier
inline constexpr std::size_t kMaxFrameBytes = 64;
inline constexpr std::uint8_t kNopByte = 0x50;

struct CanIdFields {
  std::uint8_t source = 0;       // 7 bits
  std::uint8_t destination = 0;  // 7 bits
  bool reply_requested = false;
  std::uint16_t prefix = 0;  // 13 bits
};

[[nodiscard]] constexpr std::uint32_t make_can_id(const CanIdFields& f) {
  return (static_cast<std::uint32_t>(f.prefix & kMaxPrefix) << 16) |
         (f.reply_requested ? kReplyRequestedBit : 0u) | (static_cast<std::uint32_t>(f.source & 0x7fu) << 8) |
         static_cast<std::uint32_t>(f.destination & 0x7fu);
}

[[nodiscard]] constexpr CanIdFields parse_can_id(std::uint32_t id) {
  CanIdFields f;
  f.destination = static_cast<std::uint8_t>(id & 0x7fu);
  f.source = static_cast<std::uint8_t>((id >> 8) & 0x7fu);
  f.reply_requested = (id & kReplyRequestedBit) != 0;
  f.prefix = static_cast<std::uint16_t>((id >> 16) & kMaxPrefix);
  return f;
}

// The ID a server answers with: from itself to the requester, same prefix, no reply bit.
[[nodiscard]] constexpr std::uint32_t reply_can_id(std::uint32_t request_id, std::uint8_t own_id) {
  const CanIdFields req = parse_can_id(request_id);
  return make_can_id({own_id, req.source, false, req.prefix});
}

[[nodiscard]] constexpr bool addressed_to(std::uint32_t id, std::uint8_t own_id) {
  const std::uint8_t dest = parse_can_id(id).destination;
  return dest == (own_id & 0x7fu) || dest == kBroadcastId;
}

// A standard CAN frame holds an 11-bit identifier, so anything above 0x7ff needs the 29-bit extended form
// (moteus' text says 0x7fff; a reply from servo 8 to host 0, id 0x800, already does not fit 11 bits).
[[nodiscard]] constexpr bool needs_extended_frame(std::uint32_t id) {
  return id > kMaxStandardCanId;
}

// Smallest CAN-FD payload length >= n (0..8, 12, 16, 20, 24, 32, 48, 64); nullopt above 64.
[[nodiscard]] constexpr std::optional<std::size_t> round_up_fd_length(std::size_t n) {
  constexpr std::array<std::size_t, 7> kSteps{12, 16, 20, 24, 32, 48, 64};
  if (n <= 8) return n;
  for (const std::size_t s : kSteps) {
    if (n <= s) return s;
  }
  return std::nullopt;
}

// CAN-FD data length code for a valid FD payload length, nullopt for a length that is not one.
[[nodiscard]] constexpr std::optional<std::uint8_t> fd_length_to_dlc(std::size_t len) {
  constexpr std::array<std::size_t, 16> kLen{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (std::size_t i = 0; i < kLen.size(); ++i) {
    if (kLen[i] == len) return static_cast<std::uint8_t>(i);
  }
  return std::nullopt;
}

[[nodiscard]] constexpr std::size_t dlc_to_fd_length(std::uint8_t dlc) {
  constexpr std::array<std::size_t, 16> kLen{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  return kLen[dlc & 0x0fu];
}

// Fills bytes [size, rounded) with NOP and returns the rounded length; nullopt (buffer untouched) if the
// rounded length does not fit `buf` or size exceeds 64.
[[nodiscard]] constexpr std::optional<std::size_t> pad_to_fd_length(std::span<std::uint8_t> buf,
                                                                    std::size_t size) {
  const auto rounded = round_up_fd_length(size);
  if (!rounded || *rounded > buf.size()) return std::nullopt;
  for (std::size_t i = size; i < *rounded; ++i) buf[i] = kNopByte;
  return rounded;
}

}  // namespace focrt::protocol
