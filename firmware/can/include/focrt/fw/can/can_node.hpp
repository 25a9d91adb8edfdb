// One firmware CAN node: the register server of libs/protocol over this servo's register map
// (register_handler.hpp) and its diagnostic console (console.hpp) on tunnel channel 1, with the simulated
// flash the console persists to. poll() is the main loop's entry for one received frame: it returns the
// reply to send, if the frame asked for one (source and destination swapped). At construction it loads the
// configuration from flash (falling back to the given defaults). Main loop only, never the ISR; no heap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "focrt/fw/can/config_flash.hpp"
#include "focrt/fw/can/console.hpp"
#include "focrt/fw/can/register_handler.hpp"
#include "focrt/protocol/diagnostic.hpp"
#include "focrt/protocol/register_server.hpp"

namespace focrt::fw::can {

inline constexpr std::size_t kDefaultFlashBytes = 1024;

template <class ServoT, typename T = float, std::size_t kFlashBytes = kDefaultFlashBytes>
requires CanServo<ServoT, T>
class CanNode {
 public:
  using Flash = SimulatedFlash<kFlashBytes>;

  CanNode(ServoT& servo, std::uint8_t own_id, Flash& flash, const ServoConfig<T>& defaults)
      : servo_(servo),
        registers_(servo, own_id),
        console_(servo, flash, defaults),
        dispatch_{this},
        server_(dispatch_, own_id) {
    ServoConfig<T> cfg{};
    boot_load_ = load_config(flash.bytes(), defaults, cfg);
    if (boot_load_ != FlashLoad::kOk || !servo.configure(cfg)) {
      if (boot_load_ == FlashLoad::kOk) boot_load_ = FlashLoad::kBadValue;
      configured_ = servo.configure(defaults);
    } else {
      configured_ = true;
    }
    registers_.refresh_limits();
  }
  CanNode(const CanNode&) = delete;
  CanNode& operator=(const CanNode&) = delete;

  // Main loop: serve one received frame. The reply span in the result stays valid until the next poll().
  protocol::ServeResult poll(std::uint32_t can_id, std::span<const std::uint8_t> payload) {
    return server_.serve(can_id, payload);
  }

  [[nodiscard]] FlashLoad boot_load() const { return boot_load_; }
  [[nodiscard]] bool configured() const { return configured_; }
  [[nodiscard]] std::uint8_t own_id() const { return server_.own_id(); }
  [[nodiscard]] const ServoRegisterHandler<ServoT, T>& registers() const { return registers_; }
  [[nodiscard]] DiagnosticConsole<ServoT, T, kFlashBytes>& console() { return console_; }

 private:
  // The handler the protocol server sees: registers to the register map, tunnel channel 1 to the console
  // (0x40 data in; 0x42 polls and the flow-controlled 0x44 polls, whose held packet the server keeps, out).
  struct Dispatch {
    CanNode* node;
    void begin_frame() { node->registers_.begin_frame(); }
    void end_frame() { node->registers_.end_frame(); }
    std::uint32_t write_register(std::uint16_t reg, T value) {
      return node->registers_.write_register(reg, value);
    }
    protocol::ReadResult<T> read_register(std::uint16_t reg) { return node->registers_.read_register(reg); }
    void stream_write(std::uint32_t channel, std::span<const std::uint8_t> bytes) {
      if (channel != protocol::kDiagnosticChannel) return;
      node->console_.write(bytes);
      if (node->console_.take_config_changed()) node->registers_.refresh_limits();
    }
    std::size_t stream_read(std::uint32_t channel, std::span<std::uint8_t> out) {
      if (channel != protocol::kDiagnosticChannel) return 0;
      return node->console_.read(out);
    }
  };

  ServoT& servo_;
  ServoRegisterHandler<ServoT, T> registers_;
  DiagnosticConsole<ServoT, T, kFlashBytes> console_;
  Dispatch dispatch_;
  protocol::RegisterServer<Dispatch, T> server_;
  FlashLoad boot_load_ = FlashLoad::kEmpty;
  bool configured_ = false;
};

}  // namespace focrt::fw::can
