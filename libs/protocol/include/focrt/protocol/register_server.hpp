// RegisterServer: the server side of the moteus register protocol, templated over a handler that owns the
// actual registers (the firmware's command double buffer and telemetry). It takes one received frame,
// validates all of it first (frame_parser.hpp), then applies writes and answers reads strictly in frame
// order, and builds the reply frame: reply subframes grouped by consecutive register and type, write-error
// and read-error subframes for unknown, read-only, write-only or rejected registers — and only when the CAN
// ID asks for a reply. It must never hand the handler a register outside the register map, a write to a
// read-only register, or a float that is ±inf or above the register's write bound (max_write_magnitude: the
// int32 range, 1000 for the pwm class); NaN ("not set") passes through. No heap; meant for the firmware main
// loop, not the ISR.
//
// Handler interface (T = the scalar the handler works in, float on the MCU):
//   std::uint32_t write_register(std::uint16_t reg, T value);    // 0 = applied, else an error code
//   ReadResult<T> read_register(std::uint16_t reg);              // value, or error != 0
// optional:
//   void begin_frame();   // before the first operation of a valid frame (prepare the next command buffer)
//   void end_frame();     // after the last one (commit / swap the command buffer)
//   void stream_write(std::uint32_t channel, std::span<const std::uint8_t> bytes);   // 0x40 data
//   std::size_t stream_read(std::uint32_t channel, std::span<std::uint8_t> out);     // for 0x41 / 0x43
// moteus semantics that belong to the handler: a write of the mode register resets the pending command to
// its defaults before the frame's other registers are applied (moteus requires mode to come first).
//
// Flow-controlled stream (0x44 poll -> 0x43 reply), for channels below kStreamFlowChannels: the server
// holds the last packet it sent on the channel (number N and its bytes) until the client acknowledges it.
// The client sends, in each 0x44, the number of the last 0x43 it received and adopts whatever number the
// server answers with.
//   - a poll acknowledging N releases packet N and answers with the next bytes from stream_read() (at
//     most the poll's maximum and what fits the frame) as packet N+1 (mod 256); with no new bytes it
//     answers N with 0 bytes (and holds that empty packet), so the client's acknowledgement stays N;
//   - a poll with any other number retransmits packet N unchanged, so a lost reply loses no stream bytes
//     and a new client's first poll (number 0) picks up where the server is.
// Before the first packet the server holds packet 0 with no bytes. A poll without the reply bit changes
// nothing. On channels at or above kStreamFlowChannels a 0x44 is answered with the poll's own number and
// no bytes (those channels stay readable with 0x42). 0x42 reads new bytes as before and drops the held
// packet's bytes (its number stays): moteus clients drain a stream with 0x42 polls before a session
// (Stream.flush_read after "tel stop"), and a packet a previous client received but never acknowledged
// must not then reach the new client's first 0x44 as if it were the answer to its command.
#pragma once

#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>

#include "focrt/protocol/can_id.hpp"
#include "focrt/protocol/frame_parser.hpp"
#include "focrt/protocol/frame_writer.hpp"
#include "focrt/protocol/registers.hpp"

namespace focrt::protocol {

// Error numbers carried in write-error (0x30) / read-error (0x31) subframes. focrt's own numbering: the
// moteus documentation does not define them.
namespace register_error {
inline constexpr std::uint32_t kUnknownRegister = 1;
inline constexpr std::uint32_t kNotWritable = 2;  // read-only register
inline constexpr std::uint32_t kNotReadable = 3;  // write-only register
inline constexpr std::uint32_t kOutOfRange = 4;   // float value no integer encoding could carry
inline constexpr std::uint32_t kUnsupported = 5;  // in the map but not implemented by this handler
inline constexpr std::uint32_t kRejected = 6;     // value refused by the handler (e.g. invalid mode)
}  // namespace register_error

template <typename T>
struct ReadResult {
  T value{};
  std::uint32_t error = 0;
};

template <typename H, typename T>
concept RegisterHandler = requires(H& h, std::uint16_t reg, T v) {
  { h.write_register(reg, v) } -> std::convertible_to<std::uint32_t>;
  { h.read_register(reg) } -> std::same_as<ReadResult<T>>;
};

struct ServeResult {
  bool addressed = false;  // destination was our id or broadcast
  ParseStatus parse{};
  bool send_reply = false;
  std::uint32_t reply_id = 0;
  std::span<const std::uint8_t> reply{};  // padded to a CAN-FD length; valid until the next serve()
  std::uint16_t writes_applied = 0;
  std::uint16_t write_errors = 0;
  std::uint16_t reads_answered = 0;
  std::uint16_t read_errors = 0;
  bool reply_overflow = false;  // something that should have been answered did not fit 64 bytes
};

// Channels 0 .. kStreamFlowChannels-1 keep flow-controlled stream state (moteus' console is channel 1).
inline constexpr std::uint32_t kStreamFlowChannels = 4;

template <typename Handler, typename T = float>
requires RegisterHandler<Handler, T>
class RegisterServer {
 public:
  RegisterServer(Handler& handler, std::uint8_t own_id) : handler_(handler), own_id_(own_id) {}

  void set_own_id(std::uint8_t id) { own_id_ = id; }
  [[nodiscard]] std::uint8_t own_id() const { return own_id_; }

  ServeResult serve(std::uint32_t can_id, std::span<const std::uint8_t> payload) {
    ServeResult r;
    reply_.clear();
    pending_count_ = 0;
    if (!addressed_to(can_id, own_id_)) return r;
    r.addressed = true;
    r.parse = frame_.parse(payload);
    if (!r.parse.ok()) return r;  // nothing of a bad frame reaches the handler

    const bool want_reply = parse_can_id(can_id).reply_requested;
    if constexpr (requires { handler_.begin_frame(); }) handler_.begin_frame();
    for (const Operation& op : frame_.operations()) {
      switch (op.kind) {
        case OpKind::kWrite:
          apply_write(op, want_reply, r);
          break;
        case OpKind::kRead:
          if (want_reply) answer_read(op, r);
          break;
        case OpKind::kStreamClientToServer:
        case OpKind::kStreamPoll:
        case OpKind::kStreamPollFlow:
          handle_stream(op, want_reply, r);
          break;
        default:
          break;  // replies and errors are for clients
      }
    }
    if constexpr (requires { handler_.end_frame(); }) handler_.end_frame();
    flush_pending(r);

    if (want_reply && !reply_.empty()) {
      r.send_reply = true;
      r.reply_id = reply_can_id(can_id, own_id_);
      r.reply = reply_.finish();
    }
    return r;
  }

 private:
  void apply_write(const Operation& op, bool want_reply, ServeResult& r) {
    for (std::uint32_t i = 0; i < op.count; ++i) {
      const std::uint32_t number = op.start + i;
      const RegisterInfo* info = find_register(number);
      std::uint32_t err = 0;
      if (info == nullptr) {
        err = register_error::kUnknownRegister;
      } else if (!info->writable()) {
        err = register_error::kNotWritable;
      } else {
        const Value v = frame_.value(op, i);
        const T x = decode_value<T>(info->scaling, v);
        if (!std::isnan(x) && !(std::fabs(x) <= max_write_magnitude<T>(info->scaling))) {
          err = register_error::kOutOfRange;
        } else {
          err = static_cast<std::uint32_t>(handler_.write_register(info->number, x));
        }
      }
      if (err == 0) {
        ++r.writes_applied;
        continue;
      }
      ++r.write_errors;
      if (want_reply) {
        flush_pending(r);
        if (!reply_.add_write_error(number, err)) r.reply_overflow = true;
      }
    }
  }

  void answer_read(const Operation& op, ServeResult& r) {
    for (std::uint32_t i = 0; i < op.count; ++i) {
      const std::uint32_t number = op.start + i;
      const RegisterInfo* info = find_register(number);
      std::uint32_t err = 0;
      ReadResult<T> value{};
      if (info == nullptr) {
        err = register_error::kUnknownRegister;
      } else if (!info->readable()) {
        err = register_error::kNotReadable;
      } else {
        value = handler_.read_register(info->number);
        err = value.error;
      }
      if (err != 0) {
        ++r.read_errors;
        flush_pending(r);
        if (!reply_.add_read_error(number, err)) r.reply_overflow = true;
        continue;
      }
      ++r.reads_answered;
      const Value v = encode_value<T>(info->scaling, op.type, value.value);
      if (pending_count_ > 0 && (pending_[0].type != v.type || number != pending_start_ + pending_count_ ||
                                 pending_count_ == kPending)) {
        flush_pending(r);
      }
      if (pending_count_ == 0) pending_start_ = number;
      pending_[pending_count_++] = v;
    }
  }

  void handle_stream(const Operation& op, bool want_reply, ServeResult& r) {
    if constexpr (requires(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
                    handler_.stream_write(op.start, in);
                    { handler_.stream_read(op.start, out) } -> std::convertible_to<std::size_t>;
                  }) {
      if (op.kind == OpKind::kStreamClientToServer) handler_.stream_write(op.start, frame_.stream_bytes(op));
      if (!want_reply) return;
      if (op.kind == OpKind::kStreamPollFlow) {
        handle_flow_poll(op, r);
        return;
      }
      if (op.kind == OpKind::kStreamPoll && op.start < kStreamFlowChannels) flow_[op.start].size = 0;
      std::size_t room = reply_.stream_room(op.start);
      if (op.kind == OpKind::kStreamPoll && op.count < room) room = op.count;
      std::array<std::uint8_t, kMaxFrameBytes> out{};
      std::size_t n = handler_.stream_read(op.start, std::span<std::uint8_t>(out.data(), room));
      if (n > room) n = room;
      if (!reply_.add_stream_data(false, op.start, std::span<const std::uint8_t>(out.data(), n))) {
        r.reply_overflow = true;
      }
    } else {
      (void)op;
      (void)want_reply;
      (void)r;
    }
  }

  // 0x44: see the flow-controlled stream semantics at the top of this file.
  void handle_flow_poll(const Operation& op, ServeResult& r) {
    if constexpr (requires(std::span<std::uint8_t> out) {
                    { handler_.stream_read(op.start, out) } -> std::convertible_to<std::size_t>;
                  }) {
      if (op.start >= kStreamFlowChannels) {
        if (!reply_.add_stream_flow_data(op.start, op.packet, {})) r.reply_overflow = true;
        return;
      }
      FlowPacket& held = flow_[op.start];
      if (op.packet == held.number) {
        std::size_t room = reply_.stream_flow_room(op.start);
        if (op.count < room) room = op.count;
        std::array<std::uint8_t, kMaxFrameBytes> out{};
        std::size_t n = handler_.stream_read(op.start, std::span<std::uint8_t>(out.data(), room));
        if (n > room) n = room;
        if (n > 0) held.number = static_cast<std::uint8_t>(held.number + 1);
        for (std::size_t i = 0; i < n; ++i) held.bytes[i] = out[i];
        held.size = static_cast<std::uint8_t>(n);
      }
      if (!reply_.add_stream_flow_data(op.start, held.number,
                                       std::span<const std::uint8_t>(held.bytes.data(), held.size))) {
        r.reply_overflow = true;
      }
    } else {
      (void)op;
      (void)r;
    }
  }

  // Writes the pending reply block; if it does not fit whole, the longest prefix that does.
  void flush_pending(ServeResult& r) {
    if (pending_count_ == 0) return;
    std::size_t n = pending_count_;
    while (n > 0 && !reply_.add_values(BlockKind::kReply, pending_start_,
                                       std::span<const Value>(pending_.data(), n))) {
      --n;
    }
    if (n < pending_count_) r.reply_overflow = true;
    pending_count_ = 0;
  }

  static constexpr std::size_t kPending = kMaxFrameBytes;

  // The last 0x43 packet sent on one channel, held until the client acknowledges it.
  struct FlowPacket {
    std::uint8_t number = 0;
    std::uint8_t size = 0;
    std::array<std::uint8_t, kMaxFrameBytes> bytes{};
  };

  Handler& handler_;
  std::uint8_t own_id_;
  ParsedFrame frame_{};
  FrameWriter reply_{};
  std::array<Value, kPending> pending_{};
  std::size_t pending_count_ = 0;
  std::uint32_t pending_start_ = 0;
  std::array<FlowPacket, kStreamFlowChannels> flow_{};
};

}  // namespace focrt::protocol
