// The two example frames of moteus docs/protocol/can.md, with the values the documentation annotates.
// The documented physical values are given in degrees, degrees/s, N·m, V and °C; the test converts degrees
// to revolutions itself (1 rev = 360°). The document writes the feedforward torque 0xff50 = -176 as
// "1.76 N*m"; with the torque int16 LSB of 0.01 N·m the raw -176 is -1.76 N·m, which is what is tested.
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "focrt/protocol/protocol.hpp"
#include "test_helpers.hpp"

namespace focrt::protocol {
namespace {

using test::from_hex;
using test::to_hex;

const std::string kCommandHex = "01000a07206000200150ff140400130d";
const std::string kReplyHex = "2404000a005000000170ff230d181400";

PositionFormat int16_command_format() {
  PositionFormat f;
  f.position = f.velocity = f.feedforward_torque = Resolution::kInt16;
  return f;
}

QueryFormat documented_query() {
  QueryFormat q;
  q.mode = q.position = q.velocity = q.torque = Resolution::kInt16;
  q.voltage = q.temperature = q.fault = Resolution::kInt8;
  return q;
}

TEST(ProtocolMoteusExample, CommandBuildersProduceTheDocumentedCommandFrame) {
  PositionCommand<double> c;
  c.position_rev = 3.456 / 360.0;
  c.velocity_rev_s = 25.92 / 360.0;
  c.feedforward_torque_Nm = -1.76;
  FrameWriter w;
  ASSERT_TRUE(add_position(w, c, int16_command_format()));
  ASSERT_TRUE(add_query(w, documented_query()));
  EXPECT_EQ(to_hex(w.data()), kCommandHex);
  EXPECT_EQ(w.finish().size(), 16u);  // already a CAN-FD length: no padding
}

TEST(ProtocolMoteusExample, DocumentedCommandFrameParsesToTheAnnotatedOperations) {
  ParsedFrame f;
  ASSERT_TRUE(f.parse(from_hex(kCommandHex)).ok());
  const auto ops = f.operations();
  ASSERT_EQ(ops.size(), 4u);
  EXPECT_EQ(ops[0].kind, OpKind::kWrite);
  EXPECT_EQ(ops[0].type, ValueType::kInt8);
  EXPECT_EQ(ops[0].start, 0x000u);
  EXPECT_EQ(ops[0].count, 1u);
  EXPECT_EQ(f.value(ops[0], 0).integer, 10);  // position mode

  EXPECT_EQ(ops[1].kind, OpKind::kWrite);
  EXPECT_EQ(ops[1].type, ValueType::kInt16);
  EXPECT_EQ(ops[1].start, 0x020u);
  EXPECT_EQ(ops[1].count, 3u);
  EXPECT_EQ(f.value(ops[1], 0).integer, 96);
  EXPECT_EQ(f.value(ops[1], 1).integer, 288);
  EXPECT_EQ(f.value(ops[1], 2).integer, -176);
  EXPECT_DOUBLE_EQ(decode_value<double>(Scaling::kPosition, f.value(ops[1], 0)) * 360.0, 3.456);
  EXPECT_DOUBLE_EQ(decode_value<double>(Scaling::kVelocity, f.value(ops[1], 1)) * 360.0, 25.92);
  EXPECT_DOUBLE_EQ(decode_value<double>(Scaling::kTorque, f.value(ops[1], 2)), -1.76);

  EXPECT_EQ(ops[2].kind, OpKind::kRead);
  EXPECT_EQ(ops[2].type, ValueType::kInt16);
  EXPECT_EQ(ops[2].start, 0x000u);
  EXPECT_EQ(ops[2].count, 4u);
  EXPECT_EQ(ops[3].kind, OpKind::kRead);
  EXPECT_EQ(ops[3].type, ValueType::kInt8);
  EXPECT_EQ(ops[3].start, 0x00du);
  EXPECT_EQ(ops[3].count, 3u);
}

TEST(ProtocolMoteusExample, DocumentedReplyDecodesToTheAnnotatedState) {
  ServoState<double> s;
  ASSERT_TRUE(parse_servo_reply(from_hex(kReplyHex), s).ok());
  ASSERT_TRUE(s.mode.has_value());
  EXPECT_EQ(*s.mode, 10);
  EXPECT_DOUBLE_EQ(s.position_rev * 360.0, 2.88);
  EXPECT_DOUBLE_EQ(s.velocity_rev_s * 360.0, 23.04);
  EXPECT_DOUBLE_EQ(s.torque_Nm, -1.44);
  EXPECT_DOUBLE_EQ(s.voltage_V, 12.0);
  EXPECT_DOUBLE_EQ(s.temperature_C, 20.0);
  ASSERT_TRUE(s.fault.has_value());
  EXPECT_EQ(*s.fault, 0);
  EXPECT_TRUE(std::isnan(s.q_current_A));  // not in the reply
  EXPECT_FALSE(s.trajectory_complete.has_value());
}

struct DocumentedServo {
  std::vector<std::pair<std::uint16_t, double>> writes;
  std::uint32_t write_register(std::uint16_t reg, double v) {
    writes.emplace_back(reg, v);
    return 0;
  }
  ReadResult<double> read_register(std::uint16_t reg) {
    switch (reg) {
      case reg::kMode:
        return {10.0, 0};
      case reg::kPosition:
        return {2.88 / 360.0, 0};
      case reg::kVelocity:
        return {23.04 / 360.0, 0};
      case reg::kTorque:
        return {-1.44, 0};
      case reg::kVoltage:
        return {12.0, 0};
      case reg::kTemperature:
        return {20.0, 0};
      case reg::kFault:
        return {0.0, 0};
      default:
        return {0.0, register_error::kUnsupported};
    }
  }
};

TEST(ProtocolMoteusExample, ServerAnswersTheDocumentedCommandWithTheDocumentedReply) {
  DocumentedServo servo;
  RegisterServer<DocumentedServo, double> server(servo, 1);
  const auto cmd = from_hex(kCommandHex);
  const ServeResult r = server.serve(0x8001, cmd);
  ASSERT_TRUE(r.parse.ok());
  ASSERT_TRUE(r.send_reply);
  EXPECT_EQ(r.reply_id, 0x100u);
  EXPECT_EQ(to_hex(r.reply), kReplyHex);
  ASSERT_EQ(servo.writes.size(), 4u);
  EXPECT_EQ(servo.writes[0].first, reg::kMode);
  EXPECT_EQ(servo.writes[0].second, 10.0);
  EXPECT_DOUBLE_EQ(servo.writes[1].second * 360.0, 3.456);
  EXPECT_DOUBLE_EQ(servo.writes[2].second * 360.0, 25.92);
  EXPECT_DOUBLE_EQ(servo.writes[3].second, -1.76);
}

}  // namespace
}  // namespace focrt::protocol
