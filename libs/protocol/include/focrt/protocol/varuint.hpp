// varuint: the variable-length unsigned integer of the moteus/mjlib multiplex format (7 data bits per byte,
// least significant group first, MSB set = more bytes follow, at most 5 bytes for one uint32). Encoding never
// writes past the given buffer and decoding never reads past the given bytes; neither must ever accept a
// value that does not fit 32 bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace focrt::protocol {

inline constexpr std::size_t kMaxVaruintBytes = 5;

enum class VaruintError : std::uint8_t {
  kNone = 0,
  kTruncated,  // the bytes ran out while the continuation bit was still set (or there were none)
  kOverlong,   // more than 5 bytes, or a 5th byte carrying bits above bit 31
};

struct VaruintDecode {
  std::uint32_t value = 0;
  std::size_t size = 0;  // bytes consumed; 0 on error
  VaruintError error = VaruintError::kNone;
};

[[nodiscard]] constexpr std::size_t varuint_size(std::uint32_t value) {
  std::size_t n = 1;
  while (value >= 0x80u) {
    value >>= 7;
    ++n;
  }
  return n;
}

// Returns the number of bytes written, or 0 (nothing written) when `out` is too small.
[[nodiscard]] constexpr std::size_t encode_varuint(std::uint32_t value, std::span<std::uint8_t> out) {
  const std::size_t n = varuint_size(value);
  if (n > out.size()) return 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto group = static_cast<std::uint8_t>(value & 0x7fu);
    value >>= 7;
    out[i] = static_cast<std::uint8_t>(group | (i + 1 < n ? 0x80u : 0x00u));
  }
  return n;
}

// Non-minimal encodings (e.g. 0x80 0x00 for 0) are accepted: the format only bounds the length.
[[nodiscard]] constexpr VaruintDecode decode_varuint(std::span<const std::uint8_t> in) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < kMaxVaruintBytes; ++i) {
    if (i >= in.size()) return {0, 0, VaruintError::kTruncated};
    const std::uint8_t byte = in[i];
    // The 5th byte holds bits 28..31 only; anything above would not fit a uint32.
    if (i == kMaxVaruintBytes - 1 && (byte & 0xf0u) != 0) return {0, 0, VaruintError::kOverlong};
    value |= static_cast<std::uint32_t>(byte & 0x7fu) << (7 * i);
    if ((byte & 0x80u) == 0) return {value, i + 1, VaruintError::kNone};
  }
  return {0, 0, VaruintError::kOverlong};
}

}  // namespace focrt::protocol
