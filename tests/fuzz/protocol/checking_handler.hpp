// A register handler for fuzzing RegisterServer: it aborts the process (so libFuzzer reports a crash) if
// anything reaches it that the protocol layer promised never to pass on — an unknown register, a write to a
// read-only register, a read of a write-only one, or a value that is neither NaN nor inside the register's
// representable range — and it answers reads with hostile values (NaN, ±inf, huge) to stress the encoder.
// Reusable by other fuzz targets that drive a RegisterServer.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <span>

#include "focrt/protocol/register_server.hpp"

namespace focrt::protocol::fuzz {

template <typename T>
struct CheckingHandler {
  int depth = 0;  // begin/end must pair
  std::uint32_t calls = 0;

  static void require(bool ok) {
    if (!ok) std::abort();
  }

  void begin_frame() {
    require(depth == 0);
    ++depth;
    ++calls;
  }
  void end_frame() {
    require(depth == 1);
    --depth;
    ++calls;
  }

  std::uint32_t write_register(std::uint16_t reg, T value) {
    ++calls;
    require(depth == 1);
    const RegisterInfo* info = find_register(reg);
    require(info != nullptr && info->writable());
    if (!std::isnan(value)) {
      require(std::isfinite(value));
      require(std::fabs(value) <= max_write_magnitude<T>(info->scaling));
      if (info->scaling == Scaling::kInt) require(value == std::round(value));
    }
    // Reject some values so the write-error path is exercised as well.
    return (reg == reg::kMode && !(value >= T(0) && value <= T(15))) ? register_error::kRejected : 0u;
  }

  ReadResult<T> read_register(std::uint16_t reg) {
    ++calls;
    const RegisterInfo* info = find_register(reg);
    require(info != nullptr && info->readable());
    constexpr T kHostile[] = {std::numeric_limits<T>::quiet_NaN(),
                              std::numeric_limits<T>::infinity(),
                              -std::numeric_limits<T>::infinity(),
                              T(1e30),
                              T(-1e30),
                              T(0.5),
                              T(-3.25),
                              T(2147483647.0),
                              T(-2147483648.0)};
    if (reg % 11 == 7) return {T(0), register_error::kUnsupported};
    return {kHostile[reg % (sizeof(kHostile) / sizeof(kHostile[0]))], 0};
  }

  void stream_write(std::uint32_t, std::span<const std::uint8_t> bytes) {
    ++calls;
    require(bytes.size() <= 64);
  }
  std::size_t stream_read(std::uint32_t channel, std::span<std::uint8_t> out) {
    ++calls;
    const std::size_t n = out.size() < (channel % 70) ? out.size() : (channel % 70);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>('a' + i % 26);
    return n + (channel % 3);  // sometimes claim more than fits: the server must clamp
  }
};

}  // namespace focrt::protocol::fuzz
