// A host client and one simulated controller on a libs/can SimBus in this process: the client builds
// frames with libs/protocol's client helpers, the controller endpoint serves them through the
// SimulatedController (the real SIL firmware + CAN node). Simulated time advances only when a test says so.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>

#include "focrt/can/sim_bus.hpp"
#include "focrt/fw/can/host/simulated_controller.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/protocol/protocol.hpp"

namespace fwcan_it {

namespace protocol = focrt::protocol;
using Controller = focrt::fw::can::host::SimulatedController<float>;

inline focrt::can::Frame frame_of(std::uint32_t id, protocol::FrameWriter& w) {
  const auto bytes = w.finish();
  focrt::can::Frame f;
  f.id = id;
  f.extended = id > 0x7ff;
  f.fd = true;
  f.brs = true;
  f.len = static_cast<std::uint8_t>(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) f.data[i] = bytes[i];
  return f;
}

// Torque constant from KV as docs/conventions.md defines it: Kt_q = (√3/2)·60/(2π·KV).
inline double kt_from_kv(double kv_rpm_V) {
  return std::sqrt(3.0) / 2.0 * 60.0 / (2.0 * 3.14159265358979323846 * kv_rpm_V);
}

class BusRig {
 public:
  explicit BusRig(std::uint8_t id = 1)
      : name_("fwcan-it-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++)),
        controller_(
            focrt::fw::can::host::controller_config_for<float>(id, focrt::motor::x4114_class<float>())),
        id_(id) {
    auto host = focrt::can::SimBus::create(name_);
    EXPECT_TRUE(host.bus) << host.error;
    host_ = std::move(host.bus);
    auto node = focrt::can::SimBus::open(name_);
    EXPECT_TRUE(node.bus) << node.error;
    node_ = std::move(node.bus);
  }

  Controller& controller() { return controller_; }

  // Sends `w` from host 0 to the controller over the bus, lets the controller's main loop serve it, and
  // returns the reply the host received over the bus (if the frame asked for one).
  std::optional<focrt::can::Frame> exchange(protocol::FrameWriter w, bool reply = true) {
    const auto f = frame_of((reply ? 0x8000u : 0u) | id_, w);
    EXPECT_EQ(host_->send(f), focrt::can::Status::kOk);
    focrt::can::Received rx;
    EXPECT_EQ(node_->receive(rx, std::chrono::milliseconds(500)), focrt::can::Status::kOk);
    const auto answer = controller_.on_frame(rx.frame);
    if (!answer) return std::nullopt;
    EXPECT_EQ(node_->send(*answer), focrt::can::Status::kOk);
    focrt::can::Received back;
    EXPECT_EQ(host_->receive(back, std::chrono::milliseconds(500)), focrt::can::Status::kOk);
    return back.frame;
  }

  // Command (optional) + query, one frame; the parsed state.
  protocol::ServoState<double> command_and_query(const protocol::FrameWriter& command,
                                                 protocol::QueryFormat q = default_query()) {
    protocol::FrameWriter w = command;
    EXPECT_TRUE(protocol::add_query(w, q));
    const auto reply = exchange(w);
    protocol::ServoState<double> s;
    EXPECT_TRUE(reply.has_value());
    if (reply) {
      EXPECT_EQ(reply->id, static_cast<std::uint32_t>(id_) << 8);
      EXPECT_TRUE(protocol::parse_servo_reply(reply->payload(), s).ok());
    }
    return s;
  }
  protocol::ServoState<double> query(protocol::QueryFormat q = default_query()) {
    return command_and_query(protocol::FrameWriter{}, q);
  }

  static protocol::QueryFormat default_query() {
    protocol::QueryFormat q;
    q.q_current = protocol::Resolution::kFloat;
    q.d_current = protocol::Resolution::kFloat;
    q.voltage = protocol::Resolution::kFloat;
    q.fault = protocol::Resolution::kInt8;
    return q;
  }

  // A console line over the tunnel; the answer, polled until it ends with "\r\n".
  std::string console(const std::string& line) {
    const std::string text = line + "\n";
    std::string out;
    std::size_t sent = 0;
    auto collect = [&](const std::optional<focrt::can::Frame>& r) {
      if (!r) return;
      protocol::ParsedFrame p;
      if (!p.parse(r->payload()).ok()) return;
      const auto b = protocol::diagnostic_reply_bytes(p, protocol::kDiagnosticChannel);
      if (b) out.append(reinterpret_cast<const char*>(b->data()), b->size());
    };
    while (sent < text.size()) {
      protocol::FrameWriter w;
      sent += protocol::add_diagnostic_write(w, protocol::kDiagnosticChannel,
                                             protocol::text_bytes(text.data() + sent, text.size() - sent));
      collect(exchange(w));
    }
    for (int i = 0; i < 50 && (out.size() < 2 || out.substr(out.size() - 2) != "\r\n"); ++i) {
      protocol::FrameWriter w;
      EXPECT_TRUE(protocol::add_diagnostic_poll(w, protocol::kDiagnosticChannel, 48));
      collect(exchange(w));
    }
    return out;
  }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::string name_;
  Controller controller_;
  std::uint8_t id_;
  std::unique_ptr<focrt::can::SimBus> host_;
  std::unique_ptr<focrt::can::SimBus> node_;
};

inline protocol::FrameWriter position_frame(const protocol::PositionCommand<double>& c) {
  protocol::FrameWriter w;
  EXPECT_TRUE(protocol::add_position(w, c));
  return w;
}
inline protocol::FrameWriter current_frame(double q_A, double d_A = 0.0) {
  protocol::FrameWriter w;
  EXPECT_TRUE(protocol::add_current(w, protocol::CurrentCommand<double>{q_A, d_A}));
  return w;
}
inline protocol::FrameWriter stop_frame() {
  protocol::FrameWriter w;
  EXPECT_TRUE(protocol::add_stop(w));
  return w;
}

}  // namespace fwcan_it
