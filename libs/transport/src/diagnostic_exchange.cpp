#include "focrt/transport/diagnostic_exchange.hpp"

#include <string_view>

#include "focrt/protocol/diagnostic.hpp"

namespace focrt::transport {

using interfaces::DiagnosticResult;

DiagnosticResult DiagnosticExchange::start(const interfaces::DiagnosticRequest& request) noexcept {
  if (request.text_length == 0 || request.text_length > request.text.size())
    return DiagnosticResult::kBadRequest;
  const std::string_view line = interfaces::request_text(request);
  if (line.find('\n') != std::string_view::npos || line.find('\r') != std::string_view::npos) {
    return DiagnosticResult::kBadRequest;
  }
  for (std::size_t i = 0; i < line.size(); ++i) out_[i] = line[i];
  out_[line.size()] = '\n';
  out_size_ = line.size() + 1;
  out_sent_ = 0;
  in_size_ = 0;
  truncated_ = false;
  have_line_ = false;
  last_was_poll_ = false;
  last_poll_empty_ = false;
  motor_id_ = request.motor_id;
  seq_ = request.seq;
  request_time_ns_ = request.publish_time_ns;
  active_ = true;
  return DiagnosticResult::kOk;
}

bool DiagnosticExchange::next_frame(protocol::FrameWriter& w) noexcept {
  if (!active_) return false;
  w.clear();
  if (out_sent_ < out_size_) {
    const auto bytes = protocol::text_bytes(out_.data() + out_sent_, out_size_ - out_sent_);
    const std::size_t n = protocol::add_diagnostic_write(w, protocol::kDiagnosticChannel, bytes);
    out_sent_ += n;
    last_was_poll_ = false;
    return n > 0;
  }
  last_was_poll_ = true;
  return protocol::add_diagnostic_poll(w, protocol::kDiagnosticChannel,
                                       static_cast<std::uint32_t>(protocol::FrameWriter::kCapacity));
}

void DiagnosticExchange::on_answer(std::span<const std::uint8_t> bytes) noexcept {
  if (!active_) return;
  for (const std::uint8_t b : bytes) {
    if (b == '\n') have_line_ = true;
    if (in_size_ < in_.size()) {
      in_[in_size_++] = static_cast<char>(b);
    } else {
      truncated_ = true;
    }
  }
  if (last_was_poll_) last_poll_empty_ = bytes.empty();
}

bool DiagnosticExchange::complete() const noexcept {
  return active_ && out_sent_ >= out_size_ && have_line_ && last_was_poll_ && last_poll_empty_;
}

void DiagnosticExchange::finish(interfaces::DiagnosticReply& reply, DiagnosticResult forced) noexcept {
  reply.motor_id = motor_id_;
  reply.seq = seq_;
  reply.request_publish_time_ns = request_time_ns_;
  reply.truncated = truncated_ ? 1 : 0;
  reply.text_length = static_cast<std::uint32_t>(in_size_);
  for (std::size_t i = 0; i < in_size_; ++i) reply.text[i] = in_[i];
  DiagnosticResult result = forced;
  if (result == DiagnosticResult::kOk) {
    // The verdict is the answer's last line: moteus-style consoles end an answer with OK or ERR <why>.
    std::string_view text(in_.data(), in_size_);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
    const std::size_t nl = text.rfind('\n');
    const std::string_view last = nl == std::string_view::npos ? text : text.substr(nl + 1);
    if (last.substr(0, 3) == "ERR") result = DiagnosticResult::kControllerError;
  }
  reply.result = result;
  reply.ok = result == DiagnosticResult::kOk ? 1 : 0;
  active_ = false;
}

}  // namespace focrt::transport
