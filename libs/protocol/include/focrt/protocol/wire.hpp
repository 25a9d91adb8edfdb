// Wire-level vocabulary of the moteus register protocol: subframe type codes, the four value types and a
// typed wire value. Everything here is a plain number on the wire; no physical meaning (that is
// registers.hpp) and no buffer handling (frame_writer.hpp / frame_parser.hpp).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace focrt::protocol {

// Value type as coded in bits 2..3 of a register subframe type.
enum class ValueType : std::uint8_t { kInt8 = 0, kInt16 = 1, kInt32 = 2, kFloat = 3 };

[[nodiscard]] constexpr std::size_t value_size(ValueType t) {
  switch (t) {
    case ValueType::kInt8:
      return 1;
    case ValueType::kInt16:
      return 2;
    case ValueType::kInt32:
      return 4;
    case ValueType::kFloat:
      return 4;
  }
  return 4;
}

namespace subframe {
inline constexpr std::uint8_t kWriteBase = 0x00;  // + 4*type, + count 1..3 in the 2 LSBs
inline constexpr std::uint8_t kReadBase = 0x10;
inline constexpr std::uint8_t kReplyBase = 0x20;
inline constexpr std::uint8_t kWriteError = 0x30;
inline constexpr std::uint8_t kReadError = 0x31;
inline constexpr std::uint8_t kStreamClientToServer = 0x40;
inline constexpr std::uint8_t kStreamServerToClient = 0x41;
inline constexpr std::uint8_t kStreamClientPoll = 0x42;
inline constexpr std::uint8_t kStreamServerToClientFlow = 0x43;  // 0x41 with a packet number
inline constexpr std::uint8_t kStreamClientPollFlow = 0x44;      // 0x42 with an acknowledged packet number
inline constexpr std::uint8_t kNop = 0x50;
}  // namespace subframe

// A register value as it travels: integer types carry a sign-extended int32 in `integer`, float in `real`.
struct Value {
  ValueType type = ValueType::kInt8;
  std::int32_t integer = 0;
  float real = 0.0f;

  [[nodiscard]] static constexpr Value int8(std::int8_t v) { return {ValueType::kInt8, v, 0.0f}; }
  [[nodiscard]] static constexpr Value int16(std::int16_t v) { return {ValueType::kInt16, v, 0.0f}; }
  [[nodiscard]] static constexpr Value int32(std::int32_t v) { return {ValueType::kInt32, v, 0.0f}; }
  [[nodiscard]] static constexpr Value float32(float v) { return {ValueType::kFloat, 0, v}; }
  friend constexpr bool operator==(const Value&, const Value&) = default;
};

// Writes `v` little-endian into out[0 .. value_size(v.type)); the caller guarantees the room.
constexpr void store_value(const Value& v, std::span<std::uint8_t> out) {
  std::uint32_t bits = 0;
  if (v.type == ValueType::kFloat) {
    bits = std::bit_cast<std::uint32_t>(v.real);
  } else {
    bits = static_cast<std::uint32_t>(v.integer);
  }
  const std::size_t n = value_size(v.type);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(bits >> (8 * i));
}

// Reads a value of type `t` from in[0 .. value_size(t)); the caller guarantees the bytes exist.
[[nodiscard]] constexpr Value load_value(ValueType t, std::span<const std::uint8_t> in) {
  const std::size_t n = value_size(t);
  std::uint32_t bits = 0;
  for (std::size_t i = 0; i < n; ++i) bits |= static_cast<std::uint32_t>(in[i]) << (8 * i);
  switch (t) {
    case ValueType::kInt8:
      return Value::int8(static_cast<std::int8_t>(static_cast<std::uint8_t>(bits)));
    case ValueType::kInt16:
      return Value::int16(static_cast<std::int16_t>(static_cast<std::uint16_t>(bits)));
    case ValueType::kInt32:
      return Value::int32(static_cast<std::int32_t>(bits));
    case ValueType::kFloat:
      return Value::float32(std::bit_cast<float>(bits));
  }
  return {};
}

}  // namespace focrt::protocol
