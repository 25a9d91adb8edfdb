#include "focrt/can/bit_timing.hpp"

#include <gtest/gtest.h>

#include <random>

namespace focrt::can {
namespace {

// A CAN FD frame with a standard id, `len` data bytes all equal to `fill` (0x55: alternating bits).
Frame fd_frame(std::uint32_t id, bool brs, std::uint8_t len = 0, std::uint8_t fill = 0x55) {
  Frame f;
  f.id = id;
  f.fd = true;
  f.brs = brs;
  f.len = len;
  f.data.fill(fill);
  return f;
}

// Hand computation: standard id 0, no data. The stuffed region SOF..CRC is 1+11+1+1+1+4 = 19 zero bits plus a
// CRC-15 of all-zero input, which is 0 (init 0): 34 zeros, so a stuff bit after every fifth zero = 6 stuff
// bits. Then CRC delimiter, ACK, ACK delimiter, 7 EOF, 3 intermission = 13 bits. 34 + 6 + 13 = 53 bits.
TEST(BitTiming, AllZeroClassicFrameMatchesHandCount) {
  Frame f;
  const FrameBits b = frame_bits(f);
  EXPECT_EQ(b.stuff_bits, 6U);
  EXPECT_EQ(b.total(), 53U);
  EXPECT_EQ(frame_duration_ns(f, BitTiming{}), 53'000);
}

TEST(BitTiming, Crc15OfZerosIsZero) {
  const std::uint8_t zeros[19] = {};
  EXPECT_EQ(crc15(zeros, 19), 0);
}

// Classic 8-byte standard frame: 98 stuffable bits + 13 = 111 bits without stuffing; at most
// floor(97 / 4) = 24 stuff bits: 135 bits. Every real frame lies in between.
TEST(BitTiming, ClassicEightByteFramesLieBetween111And135Bits) {
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    Frame f;
    f.id = rng() & kMaxStandardId;
    f.len = 8;
    for (int k = 0; k < 8; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
    const std::uint32_t bits = frame_bits(f).total();
    ASSERT_GE(bits, 111U);
    ASSERT_LE(bits, 135U);
  }
  EXPECT_EQ(worst_case_frame_bits(false, false, false, 8).total(), 135U);
}

TEST(BitTiming, ExtendedClassicWorstCaseIs160Bits) {
  // 1+11+1+1+18+1+1+1+4+64+15 = 118 stuffable, floor(117/4) = 29 stuff, + 13.
  EXPECT_EQ(worst_case_frame_bits(false, false, true, 8).total(), 160U);
}

// Hand computation of an FD frame with BRS: id 0x555 (alternating bits), DLC 8, data 0x55 x 8. No run of
// five equal bits anywhere: no dynamic stuff bits. Nominal: SOF + 11 id + RRS, IDE, FDF, res, BRS = 17, and
// CRC delimiter + ACK + ACK delimiter + EOF 7 + intermission 3 = 13. Data phase: ESI + DLC 4 + 64 data bits
// + fixed-stuffed stuff count and CRC-17 (4 + 17 bits + 6 fixed stuff bits = 27) = 96 bits at 5 Mbit/s.
TEST(BitTiming, AlternatingFdFrameWithBrsMatchesHandCount) {
  const Frame f = fd_frame(0x555, /*brs=*/true, 8);
  const FrameBits b = frame_bits(f);
  EXPECT_EQ(b.stuff_bits, 0U);
  EXPECT_EQ(b.fixed_stuff_bits, 6U);
  EXPECT_EQ(b.nominal_bits, 30U);
  EXPECT_EQ(b.data_bits, 96U);
  EXPECT_EQ(frame_duration_ns(f, BitTiming{}), 30'000 + 96 * 200);
}

// id 0x7FF, no data, BRS: SOF 0 then eleven 1s -> stuff after the 5th and 10th (2 nominal stuff bits);
// ESI 0 + DLC 0000 are five zeros -> one stuff bit in the data phase.
// Nominal 17 + 2 + 13 = 32; data 5 + 1 + 27 = 33 bits.
TEST(BitTiming, StuffBitsAreChargedToThePhaseTheyAreSentIn) {
  const Frame f = fd_frame(0x7ff, /*brs=*/true);
  const FrameBits b = frame_bits(f);
  EXPECT_EQ(b.stuff_bits, 3U);
  EXPECT_EQ(b.nominal_bits, 32U);
  EXPECT_EQ(b.data_bits, 33U);
  EXPECT_EQ(frame_duration_ns(f, BitTiming{}), 32'000 + 33 * 200);
}

TEST(BitTiming, FdFrameWithoutBrsRunsEntirelyAtTheNominalRate) {
  const Frame f = fd_frame(0x555, /*brs=*/false, 8);
  EXPECT_EQ(frame_duration_ns(f, BitTiming{}), (30 + 96) * 1000);
}

TEST(BitTiming, LongFdFramesUseCrc21WithSevenFixedStuffBits) {
  const Frame f = fd_frame(0x555, /*brs=*/true, 20);
  const FrameBits b = frame_bits(f);
  EXPECT_EQ(b.fixed_stuff_bits, 7U);
  // ESI + DLC + 160 data bits + 4 + 21 + 7.
  EXPECT_EQ(b.data_bits, 5U + 160U + 32U);
}

TEST(BitTiming, RandomFdFramesNeverExceedTheWorstCase) {
  std::mt19937 rng(11);
  for (int i = 0; i < 2000; ++i) {
    Frame f;
    f.fd = true;
    f.brs = (rng() & 1) != 0;
    f.extended = (rng() & 1) != 0;
    f.id = rng() & (f.extended ? kMaxExtendedId : kMaxStandardId);
    f.len = dlc_to_length(static_cast<std::uint8_t>(rng() % 16));
    for (int k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0 : rng());
    const FrameBits b = frame_bits(f);
    const FrameBits w = worst_case_frame_bits(true, f.brs, f.extended, f.len);
    ASSERT_LE(b.total(), w.total());
    ASSERT_LE(frame_duration_ns(f, BitTiming{}), duration_ns(w, BitTiming{}));
  }
}

TEST(BusTimeline, BackToBackFramesArriveOneFrameTimeApartAndLoadTheBusFully) {
  BusTimeline t;
  const Frame f = fd_frame(0x555, /*brs=*/true, 8);
  const std::int64_t d = 30'000 + 96 * 200;
  const std::int64_t a1 = t.schedule(f, 0);
  const std::int64_t a2 = t.schedule(f, 0);
  EXPECT_EQ(a1, d - 3'000);  // received at the end of EOF, before the 3-bit intermission
  EXPECT_EQ(a2, 2 * d - 3'000);
  EXPECT_DOUBLE_EQ(t.load(), 1.0);
}

TEST(BusTimeline, IdleGapLowersTheLoad) {
  BusTimeline t;
  Frame f;  // 53 us
  (void)t.schedule(f, 0);
  (void)t.schedule(f, 53'000 * 3);  // ready two frame times after the bus went idle
  EXPECT_DOUBLE_EQ(t.load(), 2.0 / 4.0);
}

TEST(FrameLengths, RoundUpToTheNextFdLength) {
  EXPECT_EQ(round_up_fd_length(9), 12);
  EXPECT_EQ(round_up_fd_length(33), 48);
  EXPECT_EQ(round_up_fd_length(64), 64);
  EXPECT_FALSE(round_up_fd_length(65).has_value());
  EXPECT_EQ(length_to_dlc(48), 14);
  EXPECT_EQ(dlc_to_length(13), 32);
}

}  // namespace
}  // namespace focrt::can
