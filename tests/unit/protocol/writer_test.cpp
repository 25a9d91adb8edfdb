#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "focrt/protocol/frame_parser.hpp"
#include "focrt/protocol/frame_writer.hpp"
#include "test_helpers.hpp"

namespace focrt::protocol {
namespace {

using test::to_hex;

TEST(ProtocolWriter, CountsOneToThreeGoInTheTypeByte) {
  FrameWriter w;
  const std::vector<Value> three(3, Value::int16(1));
  ASSERT_TRUE(w.add_values(BlockKind::kWrite, 0x20, three));
  EXPECT_EQ(to_hex(w.data()), "0720010001000100");
}

TEST(ProtocolWriter, CountsAboveThreeUseAVaruint) {
  FrameWriter w;
  ASSERT_TRUE(w.add_read(ValueType::kInt16, 0x000, 4));
  EXPECT_EQ(to_hex(w.data()), "140400");
}

TEST(ProtocolWriter, FloatValuesAreLittleEndianIeee) {
  FrameWriter w;
  ASSERT_TRUE(w.add_value(BlockKind::kReply, 0x001, Value::float32(1.0f)));
  EXPECT_EQ(to_hex(w.data()), "2d010000803f");  // 1.0f = 0x3f800000
}

TEST(ProtocolWriter, RefusesASubframeThatWouldExceedSixtyFourBytesAndKeepsTheFrame) {
  FrameWriter w;
  const std::vector<Value> floats(15, Value::float32(0.5f));  // 1 + 1 + 1 + 60 = 63 bytes
  ASSERT_TRUE(w.add_values(BlockKind::kWrite, 0x20, floats));
  EXPECT_EQ(w.size(), 63u);
  const std::vector<std::uint8_t> before(w.data().begin(), w.data().end());
  EXPECT_FALSE(w.add_value(BlockKind::kWrite, 0x40, Value::int8(1)));
  EXPECT_FALSE(w.add_read(ValueType::kInt8, 0x00, 1));
  EXPECT_FALSE(w.add_write_error(1, 2));
  EXPECT_TRUE(w.add_nop());
  EXPECT_FALSE(w.add_nop());
  EXPECT_EQ(w.size(), 64u);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), w.data().begin()));
}

TEST(ProtocolWriter, RefusesMixedTypesAndEmptyBlocks) {
  FrameWriter w;
  const std::vector<Value> mixed = {Value::int8(1), Value::int16(2)};
  EXPECT_FALSE(w.add_values(BlockKind::kWrite, 0, mixed));
  EXPECT_FALSE(w.add_values(BlockKind::kWrite, 0, std::span<const Value>{}));
  EXPECT_FALSE(w.add_read(ValueType::kInt8, 0, 0));
  EXPECT_TRUE(w.empty());
}

TEST(ProtocolWriter, FinishPadsWithNopToAValidLength) {
  FrameWriter w;
  const std::vector<Value> v(3, Value::int16(0));
  ASSERT_TRUE(w.add_values(BlockKind::kWrite, 0x20, v));           // 8 bytes
  ASSERT_TRUE(w.add_value(BlockKind::kWrite, 0, Value::int8(0)));  // 11 bytes
  const auto out = w.finish();
  ASSERT_EQ(out.size(), 12u);
  EXPECT_EQ(out[11], 0x50);
}

TEST(ProtocolWriter, OutputParsesBackToTheSameOperations) {
  FrameWriter w;
  const std::vector<Value> v = {Value::int32(-5), Value::int32(70000)};
  ASSERT_TRUE(w.add_values(BlockKind::kReply, 0x130, v));
  ASSERT_TRUE(w.add_read_error(0x008, 1));
  ParsedFrame f;
  ASSERT_TRUE(f.parse(w.finish()).ok());
  ASSERT_EQ(f.operations().size(), 2u);
  const Operation& op = f.operations()[0];
  EXPECT_EQ(op.kind, OpKind::kReply);
  EXPECT_EQ(op.start, 0x130u);
  EXPECT_EQ(op.count, 2u);
  EXPECT_EQ(f.value(op, 0), Value::int32(-5));
  EXPECT_EQ(f.value(op, 1), Value::int32(70000));
  EXPECT_EQ(f.operations()[1].kind, OpKind::kReadError);
}

TEST(ProtocolWriter, StreamRoomIsExactlyWhatFits) {
  FrameWriter w;
  const std::size_t room = w.stream_room(1);
  EXPECT_EQ(room, 61u);  // 64 - type - channel - length
  const std::vector<std::uint8_t> bytes(room, 'x');
  EXPECT_TRUE(w.add_stream_data(true, 1, bytes));
  EXPECT_EQ(w.size(), 64u);
}

}  // namespace
}  // namespace focrt::protocol
