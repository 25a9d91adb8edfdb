#include <array>
#include <cstdint>

#include <gtest/gtest.h>

#include "focrt/protocol/can_id.hpp"

namespace focrt::protocol {
namespace {

TEST(ProtocolCanId, DocumentedExample8001IsFromZeroToOneWithReply) {
  const CanIdFields f = parse_can_id(0x8001);
  EXPECT_EQ(f.source, 0);
  EXPECT_EQ(f.destination, 1);
  EXPECT_TRUE(f.reply_requested);
}

TEST(ProtocolCanId, DocumentedExample100IsFromOneToZeroWithoutReply) {
  const CanIdFields f = parse_can_id(0x100);
  EXPECT_EQ(f.source, 1);
  EXPECT_EQ(f.destination, 0);
  EXPECT_FALSE(f.reply_requested);
}

TEST(ProtocolCanId, PrefixOccupiesBitsSixteenToTwentyEight) {
  const std::uint32_t id = make_can_id({0x05, 0x12, true, 0x1abc});
  EXPECT_EQ(id, (0x1abcu << 16) | 0x8000u | (0x05u << 8) | 0x12u);
  const CanIdFields f = parse_can_id(id);
  EXPECT_EQ(f.prefix, 0x1abc);
  EXPECT_EQ(f.source, 0x05);
  EXPECT_EQ(f.destination, 0x12);
  EXPECT_TRUE(f.reply_requested);
  EXPECT_LE(id, 0x1fffffffu);  // fits a 29-bit extended identifier
}

TEST(ProtocolCanId, ReplyGoesFromServerBackToRequesterWithSamePrefix) {
  EXPECT_EQ(reply_can_id(0x8001, 1), 0x100u);
  EXPECT_EQ(reply_can_id((0x7u << 16) | 0x8203u, 3), (0x7u << 16) | 0x0302u);
}

TEST(ProtocolCanId, ExtendedFrameNeededAboveElevenBits) {
  EXPECT_FALSE(needs_extended_frame(0x100));
  EXPECT_FALSE(needs_extended_frame(0x7ff));
  EXPECT_TRUE(needs_extended_frame(0x800));
  EXPECT_TRUE(needs_extended_frame(0x8001));
}

TEST(ProtocolCanId, AddressedToOwnIdOrBroadcastOnly) {
  EXPECT_TRUE(addressed_to(0x8001, 1));
  EXPECT_FALSE(addressed_to(0x8002, 1));
  EXPECT_TRUE(addressed_to(0x807f, 1));
}

TEST(ProtocolCanFdLength, RoundsUpToTheNextValidLength) {
  const std::array<std::size_t, 16> valid{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (std::size_t n = 0; n <= 64; ++n) {
    std::size_t expected = 0;
    for (const std::size_t v : valid) {
      if (v >= n) {
        expected = v;
        break;
      }
    }
    ASSERT_TRUE(round_up_fd_length(n).has_value());
    EXPECT_EQ(*round_up_fd_length(n), expected) << n;
  }
  EXPECT_FALSE(round_up_fd_length(65).has_value());
}

TEST(ProtocolCanFdLength, DlcMapsOnlyValidLengths) {
  EXPECT_EQ(fd_length_to_dlc(8), 8);
  EXPECT_EQ(fd_length_to_dlc(12), 9);
  EXPECT_EQ(fd_length_to_dlc(64), 15);
  EXPECT_FALSE(fd_length_to_dlc(13).has_value());
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) EXPECT_EQ(*fd_length_to_dlc(dlc_to_fd_length(dlc)), dlc);
}

TEST(ProtocolCanFdLength, PaddingFillsWithNop) {
  std::array<std::uint8_t, 64> buf{};
  buf.fill(0xaa);
  const auto n = pad_to_fd_length(buf, 9);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(*n, 12u);
  EXPECT_EQ(buf[8], 0xaa);
  for (std::size_t i = 9; i < 12; ++i) EXPECT_EQ(buf[i], 0x50);
  EXPECT_EQ(buf[12], 0xaa);
}

}  // namespace
}  // namespace focrt::protocol
