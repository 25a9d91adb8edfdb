#include <array>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "focrt/protocol/varuint.hpp"

namespace focrt::protocol {
namespace {

// Independent size: number of 7-bit groups needed for the value's significant bits (at least one).
std::size_t groups_needed(std::uint32_t v) {
  std::size_t bits = 0;
  while (v != 0) {
    ++bits;
    v >>= 1;
  }
  return bits == 0 ? 1 : (bits + 6) / 7;
}

TEST(ProtocolVaruint, BoundaryValuesRoundTripWithExpectedLength) {
  const std::uint32_t values[] = {0u,       1u,       127u,       128u,       16383u,     16384u,
                                  2097151u, 2097152u, 268435455u, 268435456u, 0xffffffffu};
  for (const std::uint32_t v : values) {
    std::array<std::uint8_t, 5> buf{};
    const std::size_t n = encode_varuint(v, buf);
    ASSERT_EQ(n, groups_needed(v)) << v;
    const VaruintDecode d = decode_varuint(std::span<const std::uint8_t>(buf.data(), n));
    EXPECT_EQ(d.error, VaruintError::kNone);
    EXPECT_EQ(d.value, v);
    EXPECT_EQ(d.size, n);
  }
}

TEST(ProtocolVaruint, EncodesLeastSignificantGroupFirstWithContinuationBit) {
  // 300 = 0b10_0101100: low group 0x2c with MSB set, then 0x02.
  std::array<std::uint8_t, 5> buf{};
  ASSERT_EQ(encode_varuint(300, buf), 2u);
  EXPECT_EQ(buf[0], 0xac);
  EXPECT_EQ(buf[1], 0x02);
}

TEST(ProtocolVaruint, DecodeReportsTruncationWhenContinuationRunsOffTheEnd) {
  const std::vector<std::vector<std::uint8_t>> cases = {{}, {0x80}, {0xff, 0xff}, {0x80, 0x80, 0x80, 0x80}};
  for (const auto& c : cases) {
    EXPECT_EQ(decode_varuint(c).error, VaruintError::kTruncated) << c.size();
  }
}

TEST(ProtocolVaruint, DecodeReportsOverlongBeyondFiveBytesOrThirtyTwoBits) {
  const std::vector<std::uint8_t> six = {0x80, 0x80, 0x80, 0x80, 0x80, 0x00};
  const std::vector<std::uint8_t> too_big = {0xff, 0xff, 0xff, 0xff, 0x10};  // bit 32 set
  EXPECT_EQ(decode_varuint(six).error, VaruintError::kOverlong);
  EXPECT_EQ(decode_varuint(too_big).error, VaruintError::kOverlong);
  const std::vector<std::uint8_t> max = {0xff, 0xff, 0xff, 0xff, 0x0f};
  EXPECT_EQ(decode_varuint(max).value, 0xffffffffu);
}

TEST(ProtocolVaruint, DecodeStopsAtTheFirstByteWithoutContinuation) {
  const std::vector<std::uint8_t> bytes = {0x05, 0xff, 0xff};
  const VaruintDecode d = decode_varuint(bytes);
  EXPECT_EQ(d.value, 5u);
  EXPECT_EQ(d.size, 1u);
}

TEST(ProtocolVaruint, EncodeRefusesABufferTooSmallAndWritesNothing) {
  std::array<std::uint8_t, 2> buf{0x11, 0x22};
  EXPECT_EQ(encode_varuint(16384, buf), 0u);  // needs 3 bytes
  EXPECT_EQ(buf[0], 0x11);
  EXPECT_EQ(buf[1], 0x22);
}

}  // namespace
}  // namespace focrt::protocol
