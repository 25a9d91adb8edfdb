// FrameWriter builds one CAN-FD payload (at most 64 bytes) of moteus subframes into a fixed buffer it owns.
// Every add_*() is all-or-nothing: it either appends the complete subframe and returns true, or leaves the
// frame exactly as it was and returns false when the subframe would not fit. It never pads implicitly;
// finish() pads to a valid CAN-FD length with NOP. No heap; usable in firmware and host.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "focrt/protocol/can_id.hpp"
#include "focrt/protocol/varuint.hpp"
#include "focrt/protocol/wire.hpp"

namespace focrt::protocol {

enum class BlockKind : std::uint8_t { kWrite, kRead, kReply };

[[nodiscard]] constexpr std::uint8_t block_base(BlockKind k) {
  switch (k) {
    case BlockKind::kWrite:
      return subframe::kWriteBase;
    case BlockKind::kRead:
      return subframe::kReadBase;
    case BlockKind::kReply:
      return subframe::kReplyBase;
  }
  return subframe::kNop;
}

class FrameWriter {
 public:
  static constexpr std::size_t kCapacity = kMaxFrameBytes;

  constexpr FrameWriter() = default;

  constexpr void clear() { size_ = 0; }
  [[nodiscard]] constexpr std::size_t size() const { return size_; }
  [[nodiscard]] constexpr std::size_t remaining() const { return kCapacity - size_; }
  [[nodiscard]] constexpr bool empty() const { return size_ == 0; }
  [[nodiscard]] constexpr std::span<const std::uint8_t> data() const { return {buf_.data(), size_}; }

  // Bytes a block header (type byte, optional varuint count, varuint start) takes.
  [[nodiscard]] static constexpr std::size_t block_header_size(std::uint32_t start, std::uint32_t count) {
    return 1 + (count >= 1 && count <= 3 ? 0 : varuint_size(count)) + varuint_size(start);
  }

  // Write or reply block: `values` must be non-empty and all of one type.
  [[nodiscard]] constexpr bool add_values(BlockKind kind, std::uint32_t start,
                                          std::span<const Value> values) {
    if (kind == BlockKind::kRead || values.empty()) return false;
    const ValueType t = values[0].type;
    const auto count = static_cast<std::uint32_t>(values.size());
    if (static_cast<std::uint64_t>(start) + count - 1 > 0xffffffffull) return false;
    for (const Value& v : values) {
      if (v.type != t) return false;
    }
    const std::size_t need = block_header_size(start, count) + values.size() * value_size(t);
    if (need > remaining()) return false;
    put_header(kind, t, start, count);
    for (const Value& v : values) {
      store_value(v, std::span<std::uint8_t>(buf_).subspan(size_, value_size(t)));
      size_ += value_size(t);
    }
    return true;
  }

  [[nodiscard]] constexpr bool add_value(BlockKind kind, std::uint32_t reg, const Value& v) {
    return add_values(kind, reg, std::span<const Value>(&v, 1));
  }

  [[nodiscard]] constexpr bool add_read(ValueType t, std::uint32_t start, std::uint32_t count) {
    if (count == 0 || static_cast<std::uint64_t>(start) + count - 1 > 0xffffffffull) return false;
    if (block_header_size(start, count) > remaining()) return false;
    put_header(BlockKind::kRead, t, start, count);
    return true;
  }

  [[nodiscard]] constexpr bool add_write_error(std::uint32_t reg, std::uint32_t error) {
    return add_error(subframe::kWriteError, reg, error);
  }
  [[nodiscard]] constexpr bool add_read_error(std::uint32_t reg, std::uint32_t error) {
    return add_error(subframe::kReadError, reg, error);
  }

  // Stream data: type 0x40 (client -> server) or 0x41 (server -> client), varuint channel, varuint length,
  // bytes. Returns false without writing when the whole of `bytes` does not fit.
  [[nodiscard]] constexpr bool add_stream_data(bool client_to_server, std::uint32_t channel,
                                               std::span<const std::uint8_t> bytes) {
    if (bytes.size() > kCapacity) return false;
    const auto n = static_cast<std::uint32_t>(bytes.size());
    if (1 + varuint_size(channel) + varuint_size(n) + bytes.size() > remaining()) return false;
    put_byte(client_to_server ? subframe::kStreamClientToServer : subframe::kStreamServerToClient);
    put_varuint(channel);
    put_varuint(n);
    for (const std::uint8_t b : bytes) put_byte(b);
    return true;
  }

  // The most stream bytes one subframe can still carry on `channel`.
  [[nodiscard]] constexpr std::size_t stream_room(std::uint32_t channel) const {
    const std::size_t fixed = 1 + varuint_size(channel);
    if (fixed + 1 > remaining()) return 0;
    std::size_t n = remaining() - fixed - 1;
    while (n > 0 && fixed + varuint_size(static_cast<std::uint32_t>(n)) + n > remaining()) --n;
    return n;
  }

  [[nodiscard]] constexpr bool add_stream_poll(std::uint32_t channel, std::uint32_t max_bytes) {
    if (1 + varuint_size(channel) + varuint_size(max_bytes) > remaining()) return false;
    put_byte(subframe::kStreamClientPoll);
    put_varuint(channel);
    put_varuint(max_bytes);
    return true;
  }

  // Flow-controlled stream data, server -> client: type 0x43, varuint channel, the packet number (one byte),
  // varuint length, bytes. Returns false without writing when the whole of `bytes` does not fit.
  [[nodiscard]] constexpr bool add_stream_flow_data(std::uint32_t channel, std::uint8_t packet,
                                                    std::span<const std::uint8_t> bytes) {
    if (bytes.size() > kCapacity) return false;
    const auto n = static_cast<std::uint32_t>(bytes.size());
    if (1 + varuint_size(channel) + 1 + varuint_size(n) + bytes.size() > remaining()) return false;
    put_byte(subframe::kStreamServerToClientFlow);
    put_varuint(channel);
    put_byte(packet);
    put_varuint(n);
    for (const std::uint8_t b : bytes) put_byte(b);
    return true;
  }

  // The most bytes one 0x43 subframe can still carry on `channel`.
  [[nodiscard]] constexpr std::size_t stream_flow_room(std::uint32_t channel) const {
    const std::size_t fixed = 1 + varuint_size(channel) + 1;
    if (fixed + 1 > remaining()) return 0;
    std::size_t n = remaining() - fixed - 1;
    while (n > 0 && fixed + varuint_size(static_cast<std::uint32_t>(n)) + n > remaining()) --n;
    return n;
  }

  // Flow-controlled poll, client -> server: type 0x44, varuint channel, the packet number of the last 0x43
  // received (one byte: the acknowledgement), varuint maximum bytes.
  [[nodiscard]] constexpr bool add_stream_flow_poll(std::uint32_t channel, std::uint8_t packet,
                                                    std::uint32_t max_bytes) {
    if (1 + varuint_size(channel) + 1 + varuint_size(max_bytes) > remaining()) return false;
    put_byte(subframe::kStreamClientPollFlow);
    put_varuint(channel);
    put_byte(packet);
    put_varuint(max_bytes);
    return true;
  }

  [[nodiscard]] constexpr bool add_nop() {
    if (remaining() < 1) return false;
    put_byte(subframe::kNop);
    return true;
  }

  // Pads with NOP to the next CAN-FD length and returns the padded payload.
  constexpr std::span<const std::uint8_t> finish() {
    const auto padded = pad_to_fd_length(std::span<std::uint8_t>(buf_), size_);
    size_ = padded ? *padded : size_;  // size_ <= 64 always rounds to <= 64
    return data();
  }

 private:
  constexpr void put_byte(std::uint8_t b) { buf_[size_++] = b; }
  constexpr void put_varuint(std::uint32_t v) {
    size_ += encode_varuint(v, std::span<std::uint8_t>(buf_).subspan(size_));
  }
  constexpr void put_header(BlockKind kind, ValueType t, std::uint32_t start, std::uint32_t count) {
    const auto base = static_cast<std::uint8_t>(block_base(kind) | (static_cast<std::uint8_t>(t) << 2));
    if (count >= 1 && count <= 3) {
      put_byte(static_cast<std::uint8_t>(base | count));
    } else {
      put_byte(base);
      put_varuint(count);
    }
    put_varuint(start);
  }
  [[nodiscard]] constexpr bool add_error(std::uint8_t type, std::uint32_t reg, std::uint32_t error) {
    if (1 + varuint_size(reg) + varuint_size(error) > remaining()) return false;
    put_byte(type);
    put_varuint(reg);
    put_varuint(error);
    return true;
  }

  std::array<std::uint8_t, kCapacity> buf_{};
  std::size_t size_ = 0;
};

}  // namespace focrt::protocol
