// Diagnostic-console messages between the supervisor (or a tool) and focrt-can-transport: a
// DiagnosticRequest carries one console line for one motor (`conf set servo.max_current_A 20`), the
// transport tunnels it to that controller (moteus diagnostic stream, channel 1) between its real-time
// frames and answers with one DiagnosticReply holding the controller's whole answer text. Like
// messages.hpp, these are plain, trivially copyable, fixed-capacity structs that live in shared memory as
// they are: no pointers, no std::string, a version word first (readers drop other versions). The text
// is NOT NUL-terminated by contract: text_length says how many bytes of text[] are valid.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "focrt/interfaces/messages.hpp"

namespace focrt::interfaces {

// One console command line, without the trailing newline (the transport appends '\n').
inline constexpr std::size_t kDiagnosticRequestTextCapacity = 232;
// The controller's answer ("OK\r\n", "0.1\r\n", "ERR unknown key\r\n", ...). Longer answers (conf
// enumerate) are cut at the capacity and flagged `truncated`.
inline constexpr std::size_t kDiagnosticReplyTextCapacity = 920;

struct DiagnosticRequest {
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint8_t motor_id = 0;  // CAN id of the controller (must be a motor of the deployment)
  std::uint8_t reserved[3] = {};
  std::uint64_t seq = 0;             // the requester's number, echoed in the reply; +1 per request
  std::int64_t publish_time_ns = 0;  // CLOCK_MONOTONIC
  double timeout_s = 0.0;            // give up after this long (0 = the transport's default, 0.25 s)
  std::uint32_t text_length = 0;     // valid bytes of text
  std::array<char, kDiagnosticRequestTextCapacity> text{};
};

enum class DiagnosticResult : std::uint8_t {
  kOk = 0,           // the controller answered and its last line is not an error
  kControllerError,  // the controller answered "ERR ..." (the text says what)
  kTimeout,          // no complete answer within the request's timeout
  kUnknownMotor,     // motor_id is not a motor of this transport's deployment
  kBadRequest,       // empty text, text_length beyond the capacity, or a newline inside the text
  kBusError,         // a tunnel frame could not be sent
};

struct DiagnosticReply {
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint8_t motor_id = 0;
  std::uint8_t ok = 0;  // 1 exactly when result == kOk
  DiagnosticResult result = DiagnosticResult::kTimeout;
  std::uint8_t truncated = 0;  // 1 = the answer was longer than the text capacity
  std::uint64_t seq = 0;       // the request's seq
  std::int64_t request_publish_time_ns = 0;
  std::int64_t publish_time_ns = 0;
  std::uint32_t text_length = 0;
  std::uint32_t reserved = 0;
  std::array<char, kDiagnosticReplyTextCapacity> text{};

  [[nodiscard]] std::string_view text_view() const { return {text.data(), text_length}; }
};

// Copies `line` into the request; false (request unchanged) when it does not fit.
[[nodiscard]] inline bool set_request_text(DiagnosticRequest& r, std::string_view line) {
  if (line.size() > r.text.size()) return false;
  for (std::size_t i = 0; i < line.size(); ++i) r.text[i] = line[i];
  r.text_length = static_cast<std::uint32_t>(line.size());
  return true;
}

[[nodiscard]] inline std::string_view request_text(const DiagnosticRequest& r) {
  const std::size_t n = r.text_length <= r.text.size() ? r.text_length : r.text.size();
  return {r.text.data(), n};
}

static_assert(kIsShmMessage<DiagnosticRequest> && sizeof(DiagnosticRequest) == 40 + 232);
static_assert(kIsShmMessage<DiagnosticReply> && sizeof(DiagnosticReply) == 40 + 920);

template <>
struct TopicName<DiagnosticRequest> {
  static constexpr const char* kValue = "DiagnosticRequest";
};
template <>
struct TopicName<DiagnosticReply> {
  static constexpr const char* kValue = "DiagnosticReply";
};

}  // namespace focrt::interfaces
