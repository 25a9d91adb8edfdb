// The diagnostic console behind the CAN tunnel (subframes 0x40/0x41/0x42, channel 1): moteus-style text
// commands, one per line ('\n'; a '\r' before it is ignored), answered at once into an output queue the
// tunnel drains:
//   conf get KEY          -> "VALUE\r\n"                      or "ERR unknown key\r\n"
//   conf set KEY VALUE    -> "OK\r\n"                         or "ERR unknown key|out of range|bad value\r\n"
//   conf enumerate        -> "KEY VALUE\r\n" per field, then "OK\r\n"
//   conf write            -> persist to the simulated flash:  "OK\r\n" or "ERR flash full\r\n"
//   conf load             -> reload from flash:               "OK\r\n" or "ERR <why>\r\n" (config unchanged)
//   conf default          -> the firmware defaults (RAM only): "OK\r\n"
//   tel stop              -> "OK\r\n": focrt streams no console telemetry, so there is none to stop (moteus
//                            clients such as moteus_tool send it before every session)
//   d stop                -> stop the servo (gates off, a latched fault cleared, as the register mode 0):
//                            "OK\r\n" (moteus_tool --stop); the next register command takes over again
// Key names and range checks are the firmware config's (config.hpp); a new value takes effect through
// Servo::configure / set_config_value, which derive the ISR's parameters in the main loop and hand them
// over by double buffer. Not RT; no heap; never blocks: a full output queue holds the rest of a long answer
// (enumerate) until the client polls for it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "focrt/fw/can/config_flash.hpp"
#include "focrt/fw/can/register_handler.hpp"
#include "focrt/fw/can/text.hpp"
#include "focrt/fw/config.hpp"

namespace focrt::fw::can {

template <class ServoT, typename T, std::size_t kFlashBytes>
requires CanServo<ServoT, T>
class DiagnosticConsole {
 public:
  static constexpr std::size_t kLineBytes = 160;
  static constexpr std::size_t kOutputBytes = 512;

  DiagnosticConsole(ServoT& servo, SimulatedFlash<kFlashBytes>& flash, const ServoConfig<T>& defaults)
      : servo_(servo), flash_(flash), defaults_(defaults) {}

  // Client bytes in; each complete line runs at once.
  void write(std::span<const std::uint8_t> bytes) {
    for (const std::uint8_t b : bytes) {
      if (b == '\n') {
        if (overlong_) {
          reply("ERR line too long");
        } else {
          execute(TextView(line_.data(), line_size_));
        }
        line_size_ = 0;
        overlong_ = false;
      } else if (b == '\r') {
        continue;
      } else if (line_size_ < kLineBytes) {
        line_[line_size_++] = static_cast<char>(b);
      } else {
        overlong_ = true;
      }
    }
  }

  // Server bytes out (at most out.size()); returns how many.
  std::size_t read(std::span<std::uint8_t> out) {
    refill();
    std::size_t n = 0;
    while (n < out.size() && out_size_ > 0) {
      out[n++] = static_cast<std::uint8_t>(out_[out_head_]);
      out_head_ = (out_head_ + 1) % kOutputBytes;
      --out_size_;
      if (out_size_ < kOutputBytes / 2) refill();
    }
    return n;
  }

  [[nodiscard]] std::size_t pending_output() const { return out_size_; }
  // True after a command changed the configuration since the last call (the node re-derives its limits).
  [[nodiscard]] bool take_config_changed() {
    const bool c = config_changed_;
    config_changed_ = false;
    return c;
  }

 private:
  void execute(TextView line) {
    std::array<TextView, 5> tok{};
    const std::size_t n = split_tokens(line, tok);
    if (n == 0) return;  // an empty line gets no answer
    if (n == 2 && tok[0] == TextView("tel") && tok[1] == TextView("stop")) return reply("OK");
    if (n == 2 && tok[0] == TextView("d") && tok[1] == TextView("stop")) {
      servo_.command(ServoCommand<T>{});  // the default command is mode kStopped
      return reply("OK");
    }
    if (n > tok.size() || !(tok[0] == TextView("conf"))) return reply("ERR unknown command");
    if (n < 2) return reply("ERR missing subcommand");
    const TextView sub = tok[1];
    if (sub == TextView("get") && n == 3) return conf_get(tok[2]);
    if (sub == TextView("set") && n == 4) return conf_set(tok[2], tok[3]);
    if (sub == TextView("enumerate") && n == 2) {
      enumerate_next_ = 0;
      enumerating_ = true;
      refill();
      return;
    }
    if (sub == TextView("write") && n == 2) {
      return reply(save_config(flash_, servo_.config()) ? "OK" : "ERR flash full");
    }
    if (sub == TextView("load") && n == 2) {
      ServoConfig<T> cfg{};
      const FlashLoad r = load_config(flash_.bytes(), defaults_, cfg);
      if (r != FlashLoad::kOk) return reply_err(to_string(r));
      if (!servo_.configure(cfg)) return reply("ERR inconsistent configuration");
      config_changed_ = true;
      return reply("OK");
    }
    if (sub == TextView("default") && n == 2) {
      if (!servo_.configure(defaults_)) return reply("ERR inconsistent configuration");
      config_changed_ = true;
      return reply("OK");
    }
    return reply("ERR unknown command");
  }

  // Copies a token into a NUL-terminated key; false if it is too long to be any key.
  bool key_of(TextView t, std::array<char, 64>& key) {
    if (t.size() >= key.size()) return false;
    for (std::size_t i = 0; i < t.size(); ++i) key[i] = t[i];
    key[t.size()] = '\0';
    return true;
  }

  void conf_get(TextView k) {
    std::array<char, 64> key{};
    if (!key_of(k, key)) return reply("ERR unknown key");
    const auto v = config_get(servo_.config(), key.data());
    if (!v) return reply("ERR unknown key");
    std::array<char, 24> num{};
    const std::size_t len = format_float(*v, num);
    reply(TextView(num.data(), len));
  }

  void conf_set(TextView k, TextView value_text) {
    std::array<char, 64> key{};
    if (!key_of(k, key) || !config_get(servo_.config(), key.data())) return reply("ERR unknown key");
    const auto value = parse_float(value_text);
    if (!value) return reply("ERR bad value");
    const ConfigSetResult r = servo_.set_config_value(key.data(), *value);
    if (r == ConfigSetResult::kUnknownKey) return reply("ERR unknown key");
    if (r == ConfigSetResult::kOutOfRange) return reply("ERR out of range");
    config_changed_ = true;
    reply("OK");
  }

  // Emits further enumerate lines while whole lines fit the output queue.
  void refill() {
    while (enumerating_) {
      std::size_t index = 0;
      bool produced = false;
      bool fits = true;
      config_enumerate(servo_.config(), [&](const FieldInfo& f, float v) {
        if (produced || !fits || index++ != enumerate_next_) return;
        std::array<char, 96> buf{};
        std::size_t len = 0;
        for (const char* p = f.key; *p != '\0' && len < 64; ++p) buf[len++] = *p;
        buf[len++] = ' ';
        len += format_float(v, std::span<char>(buf).subspan(len, 24));
        if (len + 2 > kOutputBytes - out_size_) {
          fits = false;
          return;
        }
        push(TextView(buf.data(), len));
        push("\r\n");
        produced = true;
      });
      if (!fits) return;
      if (!produced) {                             // past the last field
        if (kOutputBytes - out_size_ < 4) return;  // "OK\r\n" waits for room
        enumerating_ = false;
        reply("OK");
        return;
      }
      ++enumerate_next_;
    }
  }

  void reply_err(const char* why) {
    push("ERR ");
    reply(why);
  }
  void reply(TextView text) {
    push(text);
    push("\r\n");
  }
  // Drops what does not fit: only a client that never polls can fill 512 bytes with short answers.
  void push(TextView text) {
    for (std::size_t i = 0; i < text.size() && out_size_ < kOutputBytes; ++i) {
      out_[(out_head_ + out_size_) % kOutputBytes] = text[i];
      ++out_size_;
    }
  }

  ServoT& servo_;
  SimulatedFlash<kFlashBytes>& flash_;
  ServoConfig<T> defaults_;
  std::array<char, kLineBytes> line_{};
  std::size_t line_size_ = 0;
  bool overlong_ = false;
  std::array<char, kOutputBytes> out_{};
  std::size_t out_head_ = 0;
  std::size_t out_size_ = 0;
  bool enumerating_ = false;
  std::size_t enumerate_next_ = 0;
  bool config_changed_ = false;
};

}  // namespace focrt::fw::can
