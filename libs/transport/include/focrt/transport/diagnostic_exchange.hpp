// One diagnostic-console exchange with one controller over the CAN tunnel (channel 1): the request line
// plus '\n' goes out in 0x40 chunks, then 0x42 polls collect the answer until it is complete. The
// firmware console answers a line at once into its output queue, so the answer is complete when at least
// one whole line ("...\r\n") has arrived and a poll then comes back empty (that also covers multi-line
// answers such as `conf enumerate`). Pure logic over FrameWriter payloads: it never sends, waits or
// allocates; focrt-can-transport drives it between its real-time frames.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/protocol/frame_writer.hpp"

namespace focrt::transport {

class DiagnosticExchange {
 public:
  // Starts an exchange; kBadRequest (and no exchange) for an empty line, a line over the capacity or one
  // holding a newline. Returns kOk when started.
  interfaces::DiagnosticResult start(const interfaces::DiagnosticRequest& request) noexcept;

  [[nodiscard]] bool active() const noexcept { return active_; }
  [[nodiscard]] std::uint8_t motor_id() const noexcept { return motor_id_; }

  // Payload of the next tunnel frame (a write chunk while request bytes remain, else a poll). Returns false
  // when the exchange is not active.
  bool next_frame(protocol::FrameWriter& w) noexcept;
  // The server's 0x41 bytes that answered the last frame (empty span: the server had nothing).
  void on_answer(std::span<const std::uint8_t> bytes) noexcept;

  // True once the answer is complete (see the header comment).
  [[nodiscard]] bool complete() const noexcept;
  // Ends the exchange and fills `reply` (result kOk / kControllerError from the answer, or `forced` when
  // not kOk, e.g. kTimeout). The reply's timestamps are the caller's.
  void finish(interfaces::DiagnosticReply& reply,
              interfaces::DiagnosticResult forced = interfaces::DiagnosticResult::kOk) noexcept;

 private:
  bool active_ = false;
  std::uint8_t motor_id_ = 0;
  std::uint64_t seq_ = 0;
  std::int64_t request_time_ns_ = 0;
  std::array<char, interfaces::kDiagnosticRequestTextCapacity + 1> out_{};
  std::size_t out_size_ = 0;
  std::size_t out_sent_ = 0;
  bool last_was_poll_ = false;
  bool last_poll_empty_ = false;
  std::array<char, interfaces::kDiagnosticReplyTextCapacity> in_{};
  std::size_t in_size_ = 0;
  bool truncated_ = false;
  bool have_line_ = false;
};

}  // namespace focrt::transport
