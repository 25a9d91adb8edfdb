// Shared helpers for the protocol unit tests: hex <-> bytes and a recording register handler.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "focrt/protocol/protocol.hpp"

namespace focrt::protocol::test {

inline std::vector<std::uint8_t> from_hex(const std::string& hex) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

inline std::string to_hex(std::span<const std::uint8_t> bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (const std::uint8_t b : bytes) {
    s.push_back(digits[b >> 4]);
    s.push_back(digits[b & 0xf]);
  }
  return s;
}

// Records every call; answers reads from a register -> value table (missing = read error 5).
struct RecordingHandler {
  std::vector<std::pair<std::uint16_t, double>> writes;
  std::vector<std::pair<std::uint16_t, double>> telemetry;
  std::vector<std::uint16_t> reads;
  int begin_calls = 0;
  int end_calls = 0;
  std::uint32_t reject_register = 0xffff;  // write_register returns kRejected for this one

  std::uint32_t write_register(std::uint16_t reg, double v) {
    writes.emplace_back(reg, v);
    return reg == reject_register ? register_error::kRejected : 0;
  }
  ReadResult<double> read_register(std::uint16_t reg) {
    reads.push_back(reg);
    for (const auto& [r, v] : telemetry) {
      if (r == reg) return {v, 0};
    }
    return {0.0, register_error::kUnsupported};
  }
  void begin_frame() { ++begin_calls; }
  void end_frame() { ++end_calls; }
  [[nodiscard]] int calls() const {
    return static_cast<int>(writes.size() + reads.size()) + begin_calls + end_calls;
  }
};

}  // namespace focrt::protocol::test
