// Frame parser: validates one whole CAN-FD payload of moteus subframes and only then exposes it as a
// fixed-capacity list of operations. A frame with any defect (truncated or overlong varuint, a count or a
// length running past the end, an unknown subframe type, an oversize payload, a register range past 2^32,
// more operations than fit the list) yields no operation at all, so no part of a bad frame can ever be
// applied. It copies the payload (<= 64 bytes) so the result does not borrow the receive buffer. It never
// reads outside the given bytes, never allocates and never interprets register meaning.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "focrt/protocol/can_id.hpp"
#include "focrt/protocol/varuint.hpp"
#include "focrt/protocol/wire.hpp"

namespace focrt::protocol {

enum class ParseError : std::uint8_t {
  kNone = 0,
  kEmpty,              // zero-length payload
  kOversize,           // more than 64 bytes
  kTruncatedVaruint,   // a varuint runs past the end of the frame
  kOverlongVaruint,    // a varuint longer than 5 bytes or above 2^32 - 1
  kTruncatedSubframe,  // values or stream bytes run past the end of the frame
  kUnknownSubframe,    // subframe type not in the protocol
  kZeroCount,          // a register block with count 0
  kCountTooLarge,      // a read asks for more registers than any reply frame could carry
  kRegisterOverflow,   // start + count - 1 exceeds the 32-bit register space
  kTooManyOperations,  // more operations than the fixed list holds
  kStreamNotAlone,     // a tunnel subframe shares its frame with another subframe (NOP padding aside)
};

[[nodiscard]] constexpr const char* to_string(ParseError e) {
  switch (e) {
    case ParseError::kNone:
      return "none";
    case ParseError::kEmpty:
      return "empty";
    case ParseError::kOversize:
      return "oversize";
    case ParseError::kTruncatedVaruint:
      return "truncated_varuint";
    case ParseError::kOverlongVaruint:
      return "overlong_varuint";
    case ParseError::kTruncatedSubframe:
      return "truncated_subframe";
    case ParseError::kUnknownSubframe:
      return "unknown_subframe";
    case ParseError::kZeroCount:
      return "zero_count";
    case ParseError::kCountTooLarge:
      return "count_too_large";
    case ParseError::kRegisterOverflow:
      return "register_overflow";
    case ParseError::kTooManyOperations:
      return "too_many_operations";
    case ParseError::kStreamNotAlone:
      return "stream_not_alone";
  }
  return "?";
}

// A read of more registers than this could never be answered inside one 64-byte reply.
inline constexpr std::uint32_t kMaxReadCount = kMaxFrameBytes;

enum class OpKind : std::uint8_t {
  kWrite,
  kRead,
  kReply,
  kWriteError,
  kReadError,
  kStreamClientToServer,
  kStreamServerToClient,
  kStreamPoll,
  kStreamServerToClientFlow,  // 0x43: server data with its packet number
  kStreamPollFlow,            // 0x44: poll acknowledging a packet number
};

struct Operation {
  OpKind kind = OpKind::kWrite;
  ValueType type = ValueType::kInt8;  // write / read / reply
  std::uint32_t start = 0;            // first register; errors: the register; stream: the channel
  std::uint32_t count = 0;            // registers; errors: the error code; stream: bytes; poll: max bytes
  std::uint8_t offset = 0;            // byte offset of the subframe type in the frame
  std::uint8_t data_offset = 0;       // byte offset of the first value / stream byte
  std::uint8_t packet = 0;            // flow-controlled stream (0x43 / 0x44): the packet number
};

struct ParseStatus {
  ParseError error = ParseError::kNone;
  std::size_t offset = 0;  // byte offset where the defect was found
  [[nodiscard]] constexpr bool ok() const { return error == ParseError::kNone; }
};

template <std::size_t kMaxOperations = 32>
class ParsedFrameN {
 public:
  static constexpr std::size_t kCapacity = kMaxOperations;

  // Validates `frame`; on success the operations are available, on failure the list is empty.
  constexpr ParseStatus parse(std::span<const std::uint8_t> frame) {
    count_ = 0;
    size_ = 0;
    status_ = parse_into(frame);
    if (!status_.ok()) count_ = 0;
    return status_;
  }

  [[nodiscard]] constexpr const ParseStatus& status() const { return status_; }
  [[nodiscard]] constexpr bool ok() const { return status_.ok(); }
  [[nodiscard]] constexpr std::span<const Operation> operations() const { return {ops_.data(), count_}; }
  [[nodiscard]] constexpr std::span<const std::uint8_t> bytes() const { return {bytes_.data(), size_}; }

  // Value `index` (< op.count) of a write or reply operation of this frame.
  // Returns a default Value for an operation that carries no values or an index past its count.
  [[nodiscard]] constexpr Value value(const Operation& op, std::uint32_t index) const {
    if ((op.kind != OpKind::kWrite && op.kind != OpKind::kReply) || index >= op.count) return {};
    const std::size_t at = op.data_offset + static_cast<std::size_t>(index) * value_size(op.type);
    if (at + value_size(op.type) > size_) return {};  // an operation of some other frame
    return load_value(op.type, std::span<const std::uint8_t>(bytes_).subspan(at, value_size(op.type)));
  }

  [[nodiscard]] constexpr std::span<const std::uint8_t> stream_bytes(const Operation& op) const {
    if (op.kind != OpKind::kStreamClientToServer && op.kind != OpKind::kStreamServerToClient &&
        op.kind != OpKind::kStreamServerToClientFlow) {
      return {};
    }
    if (static_cast<std::size_t>(op.data_offset) + op.count > size_) return {};
    return std::span<const std::uint8_t>(bytes_).subspan(op.data_offset, op.count);
  }

 private:
  struct Cursor {
    std::span<const std::uint8_t> in;
    std::size_t pos = 0;
  };

  // Reads a varuint at c.pos; on error fills `st` and returns false.
  static constexpr bool read_varuint(Cursor& c, std::uint32_t& out, ParseStatus& st) {
    const VaruintDecode d = decode_varuint(c.in.subspan(c.pos));
    if (d.error != VaruintError::kNone) {
      st = {
          d.error == VaruintError::kTruncated ? ParseError::kTruncatedVaruint : ParseError::kOverlongVaruint,
          c.pos};
      return false;
    }
    c.pos += d.size;
    out = d.value;
    return true;
  }

  constexpr ParseStatus parse_into(std::span<const std::uint8_t> frame) {
    if (frame.empty()) return {ParseError::kEmpty, 0};
    if (frame.size() > kMaxFrameBytes) return {ParseError::kOversize, kMaxFrameBytes};
    for (std::size_t i = 0; i < frame.size(); ++i) bytes_[i] = frame[i];
    size_ = frame.size();

    Cursor c{std::span<const std::uint8_t>(bytes_.data(), size_), 0};
    ParseStatus st;
    bool has_stream = false;
    while (c.pos < size_) {
      const std::size_t op_at = c.pos;
      std::uint32_t type = 0;
      if (!read_varuint(c, type, st)) return st;
      if (type == subframe::kNop) continue;

      Operation op;
      op.offset = static_cast<std::uint8_t>(op_at);
      if (type < 0x30) {
        op.kind = type < 0x10 ? OpKind::kWrite : (type < 0x20 ? OpKind::kRead : OpKind::kReply);
        op.type = static_cast<ValueType>((type >> 2) & 0x3u);
        op.count = type & 0x3u;
        if (op.count == 0) {
          const std::size_t count_at = c.pos;
          if (!read_varuint(c, op.count, st)) return st;
          if (op.count == 0) return {ParseError::kZeroCount, count_at};
        }
        const std::size_t start_at = c.pos;
        if (!read_varuint(c, op.start, st)) return st;
        if (static_cast<std::uint64_t>(op.start) + op.count - 1 > 0xffffffffull) {
          return {ParseError::kRegisterOverflow, start_at};
        }
        op.data_offset = static_cast<std::uint8_t>(c.pos);
        if (op.kind == OpKind::kRead) {
          if (op.count > kMaxReadCount) return {ParseError::kCountTooLarge, op_at};
        } else {
          const std::uint64_t need = static_cast<std::uint64_t>(op.count) * value_size(op.type);
          if (need > size_ - c.pos) return {ParseError::kTruncatedSubframe, c.pos};
          c.pos += static_cast<std::size_t>(need);
        }
      } else if (type == subframe::kWriteError || type == subframe::kReadError) {
        op.kind = type == subframe::kWriteError ? OpKind::kWriteError : OpKind::kReadError;
        if (!read_varuint(c, op.start, st)) return st;
        if (!read_varuint(c, op.count, st)) return st;
      } else if (type == subframe::kStreamClientToServer || type == subframe::kStreamServerToClient ||
                 type == subframe::kStreamClientPoll || type == subframe::kStreamServerToClientFlow ||
                 type == subframe::kStreamClientPollFlow) {
        if (count_ > 0) return {ParseError::kStreamNotAlone, op_at};
        has_stream = true;
        switch (type) {
          case subframe::kStreamClientToServer:
            op.kind = OpKind::kStreamClientToServer;
            break;
          case subframe::kStreamServerToClient:
            op.kind = OpKind::kStreamServerToClient;
            break;
          case subframe::kStreamClientPoll:
            op.kind = OpKind::kStreamPoll;
            break;
          case subframe::kStreamServerToClientFlow:
            op.kind = OpKind::kStreamServerToClientFlow;
            break;
          default:
            op.kind = OpKind::kStreamPollFlow;
            break;
        }
        if (!read_varuint(c, op.start, st)) return st;
        const bool flow = op.kind == OpKind::kStreamServerToClientFlow || op.kind == OpKind::kStreamPollFlow;
        if (flow) {
          // The packet number is one raw byte (0-255), not a varuint.
          if (c.pos >= size_) return {ParseError::kTruncatedSubframe, c.pos};
          op.packet = bytes_[c.pos++];
        }
        if (!read_varuint(c, op.count, st)) return st;
        op.data_offset = static_cast<std::uint8_t>(c.pos);
        if (op.kind != OpKind::kStreamPoll && op.kind != OpKind::kStreamPollFlow) {
          if (op.count > size_ - c.pos) return {ParseError::kTruncatedSubframe, c.pos};
          c.pos += op.count;
        }
      } else {
        return {ParseError::kUnknownSubframe, op_at};
      }

      if (has_stream && count_ > 0) return {ParseError::kStreamNotAlone, op_at};
      if (count_ >= kMaxOperations) return {ParseError::kTooManyOperations, op_at};
      ops_[count_++] = op;
    }
    return {};
  }

  std::array<std::uint8_t, kMaxFrameBytes> bytes_{};
  std::size_t size_ = 0;
  std::array<Operation, kMaxOperations> ops_{};
  std::size_t count_ = 0;
  ParseStatus status_{};
};

// 32 operations: a 64-byte frame cannot hold more, since every non-NOP subframe takes at least 2 bytes.
using ParsedFrame = ParsedFrameN<32>;

}  // namespace focrt::protocol
