// Test helpers: one simulated controller (the real SIL firmware + CAN node) and frame plumbing.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "focrt/fw/can/host/simulated_controller.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/protocol/protocol.hpp"

namespace fwcan_test {

using Controller = focrt::fw::can::host::SimulatedController<float>;
namespace protocol = focrt::protocol;

inline focrt::fw::can::host::SimulatedControllerConfig<float> x4114_config(std::uint8_t id = 1) {
  return focrt::fw::can::host::controller_config_for<float>(id, focrt::motor::x4114_class<float>());
}

inline focrt::can::Frame frame_of(std::uint32_t id, std::span<const std::uint8_t> payload) {
  focrt::can::Frame f;
  f.id = id;
  f.extended = id > 0x7ff;
  f.fd = true;
  f.brs = true;
  f.len = static_cast<std::uint8_t>(payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) f.data[i] = payload[i];
  return f;
}

inline std::optional<focrt::can::Frame> send(Controller& c, std::uint32_t id, protocol::FrameWriter w) {
  const auto bytes = w.finish();
  return c.on_frame(frame_of(id, bytes));
}

// Sends a console line over the tunnel (several frames if needed) and collects the answer by polling
// until `until` appears in it or `max_polls` polls gave nothing new.
inline std::string console(Controller& c, const std::string& line, const std::string& until = "\r\n",
                           int max_polls = 200, std::uint8_t id = 1) {
  std::string text = line + "\n";
  std::string out;
  auto collect = [&](const std::optional<focrt::can::Frame>& reply) {
    if (!reply) return;
    protocol::ParsedFrame p;
    if (!p.parse(reply->payload()).ok()) return;
    const auto bytes = protocol::diagnostic_reply_bytes(p, protocol::kDiagnosticChannel);
    if (bytes) out.append(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  };
  std::size_t sent = 0;
  while (sent < text.size()) {
    protocol::FrameWriter w;
    const auto n = protocol::add_diagnostic_write(
        w, protocol::kDiagnosticChannel, protocol::text_bytes(text.data() + sent, text.size() - sent));
    sent += n;
    collect(send(c, 0x8000u | id, w));
  }
  for (int i = 0; i < max_polls && out.find(until) == std::string::npos; ++i) {
    protocol::FrameWriter w;
    (void)protocol::add_diagnostic_poll(w, protocol::kDiagnosticChannel, 48);
    collect(send(c, 0x8000u | id, w));
  }
  return out;
}

// Torque constant of a motor from its KV as docs/conventions.md defines it: Kt_q = (√3/2)·60/(2π·KV).
inline double kt_from_kv(double kv_rpm_V) {
  return std::sqrt(3.0) / 2.0 * 60.0 / (2.0 * 3.14159265358979323846 * kv_rpm_V);
}

}  // namespace fwcan_test
