#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "focrt/protocol/frame_parser.hpp"
#include "test_helpers.hpp"

namespace focrt::protocol {
namespace {

using test::from_hex;

ParseStatus parse(const std::vector<std::uint8_t>& bytes) {
  ParsedFrame f;
  const ParseStatus st = f.parse(bytes);
  if (!st.ok()) {
    EXPECT_TRUE(f.operations().empty());
  }
  return st;
}

TEST(ProtocolParser, RejectsAnEmptyFrame) {
  EXPECT_EQ(parse({}).error, ParseError::kEmpty);
}

TEST(ProtocolParser, RejectsMoreThanSixtyFourBytes) {
  EXPECT_EQ(parse(std::vector<std::uint8_t>(65, 0x50)).error, ParseError::kOversize);
  EXPECT_TRUE(parse(std::vector<std::uint8_t>(64, 0x50)).ok());
}

TEST(ProtocolParser, AllNopFrameIsValidAndEmpty) {
  ParsedFrame f;
  EXPECT_TRUE(f.parse(from_hex("505050")).ok());
  EXPECT_TRUE(f.operations().empty());
}

TEST(ProtocolParser, RejectsATruncatedVaruintAtItsOffset) {
  // read int16, varuint count 0x80... runs off the end
  const ParseStatus st = parse(from_hex("1480"));
  EXPECT_EQ(st.error, ParseError::kTruncatedVaruint);
  EXPECT_EQ(st.offset, 1u);
  EXPECT_EQ(parse(from_hex("13")).error, ParseError::kTruncatedVaruint);  // start register missing
}

TEST(ProtocolParser, RejectsAnOverlongVaruint) {
  EXPECT_EQ(parse(from_hex("118080808080")).error, ParseError::kOverlongVaruint);
}

TEST(ProtocolParser, RejectsValuesRunningPastTheFrameEnd) {
  // write 3 x int16 at 0x20 but only 5 value bytes
  const ParseStatus st = parse(from_hex("072060002001ff"));
  EXPECT_EQ(st.error, ParseError::kTruncatedSubframe);
  EXPECT_EQ(st.offset, 2u);
  // varuint count far larger than the frame
  EXPECT_EQ(parse(from_hex("0c7f2000000000")).error, ParseError::kTruncatedSubframe);
}

TEST(ProtocolParser, RejectsStreamBytesRunningPastTheFrameEnd) {
  EXPECT_EQ(parse(from_hex("40010a616263")).error, ParseError::kTruncatedSubframe);
}

TEST(ProtocolParser, RejectsUnknownSubframeTypes) {
  for (const char* hex : {"32", "33", "3f", "45", "4f", "51", "60", "7f", "8001"}) {
    EXPECT_EQ(parse(from_hex(hex)).error, ParseError::kUnknownSubframe) << hex;
  }
  const ParseStatus st = parse(from_hex("01000a33"));
  EXPECT_EQ(st.error, ParseError::kUnknownSubframe);
  EXPECT_EQ(st.offset, 3u);
}

TEST(ProtocolParser, RejectsAZeroVaruintCount) {
  EXPECT_EQ(parse(from_hex("140000")).error, ParseError::kZeroCount);
}

TEST(ProtocolParser, RejectsAReadTooLargeForAnyReply) {
  EXPECT_EQ(parse(from_hex("104100")).error, ParseError::kCountTooLarge);  // 65 registers
}

TEST(ProtocolParser, RejectsARegisterRangePastThirtyTwoBits) {
  // read 2 x int8 starting at 0xffffffff
  EXPECT_EQ(parse(from_hex("12ffffffff0f")).error, ParseError::kRegisterOverflow);
  EXPECT_TRUE(parse(from_hex("11ffffffff0f")).ok());
}

TEST(ProtocolParser, RejectsMoreOperationsThanTheListHolds) {
  ParsedFrameN<2> f;
  EXPECT_EQ(f.parse(from_hex("110011011102")).error, ParseError::kTooManyOperations);
  EXPECT_TRUE(f.operations().empty());
  EXPECT_TRUE(f.parse(from_hex("1100110150")).ok());
}

TEST(ProtocolParser, RejectsATunnelSubframeSharingItsFrame) {
  EXPECT_EQ(parse(from_hex("110040010141")).error, ParseError::kStreamNotAlone);
  EXPECT_EQ(parse(from_hex("420140"
                           "1100"))
                .error,
            ParseError::kStreamNotAlone);
  EXPECT_TRUE(parse(from_hex("42014050505050")).ok());
}

TEST(ProtocolParser, DecodesErrorAndStreamSubframes) {
  ParsedFrame f;
  ASSERT_TRUE(f.parse(from_hex("3001023105065050")).ok());
  ASSERT_EQ(f.operations().size(), 2u);
  EXPECT_EQ(f.operations()[0].kind, OpKind::kWriteError);
  EXPECT_EQ(f.operations()[0].start, 1u);
  EXPECT_EQ(f.operations()[0].count, 2u);
  EXPECT_EQ(f.operations()[1].kind, OpKind::kReadError);
  ASSERT_TRUE(f.parse(from_hex("410103616263")).ok());
  const auto bytes = f.stream_bytes(f.operations()[0]);
  ASSERT_EQ(bytes.size(), 3u);
  EXPECT_EQ(bytes[0], 'a');
  EXPECT_EQ(bytes[2], 'c');
}

TEST(ProtocolParser, EveryTruncationOfAValidFrameIsHandledWithoutOverrun) {
  // Under ASan: cutting the documented command at every length must never read past the cut.
  const auto full = from_hex("01000a07206000200150ff140400130d");
  const std::vector<std::size_t> boundaries = {3, 11, 14};  // ends of whole subframes
  for (std::size_t n = 1; n < full.size(); ++n) {
    std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    const bool at_boundary = std::find(boundaries.begin(), boundaries.end(), n) != boundaries.end();
    EXPECT_EQ(parse(cut).ok(), at_boundary) << n;
  }
}

TEST(ProtocolParser, RandomBytesNeverCrashAndFailuresYieldNoOperations) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> len(0, 70);
  std::uniform_int_distribution<int> byte(0, 255);
  int ok = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<std::uint8_t> frame(static_cast<std::size_t>(len(rng)));
    for (auto& b : frame) b = static_cast<std::uint8_t>(byte(rng) & 0x5f);  // bias toward known types
    ParsedFrame f;
    if (f.parse(frame).ok()) {
      ++ok;
      for (const Operation& op : f.operations()) {
        if (op.kind == OpKind::kWrite || op.kind == OpKind::kReply) {
          EXPECT_LE(op.data_offset + op.count * value_size(op.type), frame.size());
        }
      }
    } else {
      EXPECT_TRUE(f.operations().empty());
    }
  }
  EXPECT_GT(ok, 0);
}

}  // namespace
}  // namespace focrt::protocol
