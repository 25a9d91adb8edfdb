// SimulatedController: one simulated motor controller as the bus sees it — the SIL firmware (servo + plant,
// firmware/targets/sil) with its CAN node (register server, diagnostic console, simulated flash) behind a
// can::Frame interface. Host only (it speaks libs/can frames); the firmware code inside is the freestanding
// code the MCU runs. on_frame() is the firmware main loop receiving one frame at the current simulated
// instant; advance() runs the ISR and plant for simulated time. It never paces itself to wall time and never
// touches a bus: focrt-fw-sim and focrt-motor-sim own the clock and the bus.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "focrt/can/frame.hpp"
#include "focrt/fw/can/can_node.hpp"
#include "focrt/fw/sil/sil_controller.hpp"
#include "focrt/protocol/can_id.hpp"

namespace focrt::fw::can::host {

template <typename T = float>
struct SimulatedControllerConfig {
  std::uint8_t id = 1;            // 7-bit CAN id (1..126)
  motor::PlantConfig<T> plant{};  // the motor and its sensors
  ServoConfig<T> defaults{};      // firmware defaults (used when the flash holds no valid image)
  sil::SilOptions<T> sil{};       // bus voltage, plant sub-steps, main-loop rate
  std::optional<std::span<const std::uint8_t>> flash_image;  // initial flash bytes (e.g. from a file)
};

// A plant/servo pair for a motor preset, with the servo's defaults describing that same motor.
template <typename T = float>
[[nodiscard]] SimulatedControllerConfig<T> controller_config_for(std::uint8_t id,
                                                                 const motor::MotorParams<T>& m,
                                                                 T pwm_rate_Hz = T(40000)) {
  SimulatedControllerConfig<T> c;
  c.id = id;
  c.plant = sil::plant_config_for(m, pwm_rate_Hz);
  c.defaults = sil::servo_config_for(c.plant);
  return c;
}

template <typename T = float>
class SimulatedController {
 public:
  using Sil = sil::SilController<T>;
  using Servo = typename Sil::ServoType;
  using Node = CanNode<Servo, T>;

  explicit SimulatedController(const SimulatedControllerConfig<T>& cfg)
      : flash_(std::make_unique<typename Node::Flash>()),
        sil_(std::make_unique<Sil>(cfg.plant, cfg.defaults, cfg.sil)),
        node_(nullptr),
        pwm_rate_Hz_(static_cast<double>(cfg.plant.pwm_frequency_Hz)) {
    if (cfg.flash_image) {
      auto dst = flash_->bytes();
      const auto& src = *cfg.flash_image;
      for (std::size_t i = 0; i < dst.size() && i < src.size(); ++i) dst[i] = src[i];
    }
    node_ = std::make_unique<Node>(sil_->servo(), cfg.id, *flash_, cfg.defaults);
  }

  // The firmware main loop receives `frame` now; returns the reply frame when the frame asked for one.
  // Frames not addressed to this id (nor broadcast), malformed frames and classic (non-FD) frames longer
  // than 8 bytes are simply not answered, as on the wire. The reply's format is the one moteus firmware
  // sends: a standard id when it fits 11 bits (the reply id is source << 8 | destination, 0x100 for id 1),
  // classic CAN when the request was classic and the reply fits 8 bytes, else CAN-FD, with bit-rate
  // switching when the request had it.
  std::optional<focrt::can::Frame> on_frame(const focrt::can::Frame& frame) {
    last_ = node_->poll(frame.id, frame.payload());
    if (!last_.send_reply) return std::nullopt;
    focrt::can::Frame reply;
    reply.id = last_.reply_id;
    reply.extended = protocol::needs_extended_frame(last_.reply_id);
    reply.fd = frame.fd || last_.reply.size() > 8;
    reply.brs = reply.fd && frame.brs;
    reply.len = static_cast<std::uint8_t>(last_.reply.size());
    for (std::size_t i = 0; i < last_.reply.size(); ++i) reply.data[i] = last_.reply[i];
    return reply;
  }

  // Runs the firmware and plant for `seconds` of simulated time, in whole PWM periods; the fraction of a
  // period left over is carried to the next call, so many small advances add up exactly.
  void advance(double seconds) {
    if (!(seconds > 0.0)) return;
    carry_periods_ += seconds * pwm_rate_Hz_;
    const double whole = std::floor(carry_periods_ + 1e-9);
    carry_periods_ -= whole;
    if (carry_periods_ < 0.0) carry_periods_ = 0.0;
    sil_->run(static_cast<std::uint32_t>(whole));
  }

  [[nodiscard]] std::uint8_t id() const { return node_->own_id(); }
  [[nodiscard]] double time_s() const { return static_cast<double>(sil_->periods()) / pwm_rate_Hz_; }
  [[nodiscard]] ServoStatus<T> status() const { return sil_->status(); }
  // The result of the last on_frame() (counts of writes, errors, reads; parse status).
  [[nodiscard]] const protocol::ServeResult& last_result() const { return last_; }
  [[nodiscard]] std::span<const std::uint8_t> flash_bytes() const { return flash_->bytes(); }
  [[nodiscard]] FlashLoad boot_load() const { return node_->boot_load(); }

  Sil& sil() { return *sil_; }
  Node& node() { return *node_; }
  const Node& node() const { return *node_; }

 private:
  // Heap-held so the controller is movable-by-pointer and the servo/node references stay put.
  std::unique_ptr<typename Node::Flash> flash_;
  std::unique_ptr<Sil> sil_;
  std::unique_ptr<Node> node_;
  double pwm_rate_Hz_;
  double carry_periods_ = 0.0;
  protocol::ServeResult last_{};
};

}  // namespace focrt::fw::can::host
