// Diagnostic stream tunnel (the moteus text console carried over CAN): packing client text into 0x40
// subframes, building 0x42 polls and flow-controlled 0x44 polls, and extracting the server's 0x41 / 0x43
// data. A tunnel subframe must be the only
// subframe of its frame (NOP padding aside), so each helper expects an empty FrameWriter. This unit moves
// bytes only; it never interprets the console commands.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "focrt/protocol/frame_parser.hpp"
#include "focrt/protocol/frame_writer.hpp"

namespace focrt::protocol {

// moteus clients use channel 1 for the diagnostic console.
inline constexpr std::uint32_t kDiagnosticChannel = 1;

[[nodiscard]] inline std::span<const std::uint8_t> text_bytes(const char* text, std::size_t length) {
  return {reinterpret_cast<const std::uint8_t*>(text), length};
}

// Packs as much of `bytes` as one frame carries into a 0x40 subframe; returns how many bytes were packed
// (the caller sends the rest in further frames). 0 if `w` is not empty or nothing fits.
[[nodiscard]] inline std::size_t add_diagnostic_write(FrameWriter& w, std::uint32_t channel,
                                                      std::span<const std::uint8_t> bytes) {
  if (!w.empty()) return 0;
  std::size_t n = w.stream_room(channel);
  if (bytes.size() < n) n = bytes.size();
  if (!w.add_stream_data(true, channel, bytes.first(n))) return 0;
  return n;
}

[[nodiscard]] inline bool add_diagnostic_poll(FrameWriter& w, std::uint32_t channel,
                                              std::uint32_t max_bytes) {
  if (!w.empty()) return false;
  return w.add_stream_poll(channel, max_bytes);
}

// Flow-controlled poll (0x44): `ack` is the packet number of the last 0x43 received (0 before the first).
// The server answers with the next packet when `ack` is the number it holds, else it resends that packet;
// the client adopts the number of every 0x43 it receives as its next `ack`.
[[nodiscard]] inline bool add_diagnostic_flow_poll(FrameWriter& w, std::uint32_t channel, std::uint8_t ack,
                                                   std::uint32_t max_bytes) {
  if (!w.empty()) return false;
  return w.add_stream_flow_poll(channel, ack, max_bytes);
}

struct DiagnosticFlowData {
  std::uint8_t packet = 0;              // the number to acknowledge in the next poll
  std::span<const std::uint8_t> bytes;  // new stream bytes (empty when the server had none)
};

// The 0x43 packet on `channel` in a parsed frame; nullopt if the frame has none for it.
[[nodiscard]] inline std::optional<DiagnosticFlowData> diagnostic_flow_reply(const ParsedFrame& f,
                                                                             std::uint32_t channel) {
  for (const Operation& op : f.operations()) {
    if (op.kind == OpKind::kStreamServerToClientFlow && op.start == channel) {
      return DiagnosticFlowData{op.packet, f.stream_bytes(op)};
    }
  }
  return std::nullopt;
}

// Server-to-client bytes on `channel` in a parsed frame; nullopt if the frame has no 0x41 subframe for it.
[[nodiscard]] inline std::optional<std::span<const std::uint8_t>> diagnostic_reply_bytes(
    const ParsedFrame& f, std::uint32_t channel) {
  for (const Operation& op : f.operations()) {
    if (op.kind == OpKind::kStreamServerToClient && op.start == channel) return f.stream_bytes(op);
  }
  return std::nullopt;
}

}  // namespace focrt::protocol
