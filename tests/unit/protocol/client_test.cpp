#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "focrt/protocol/protocol.hpp"
#include "test_helpers.hpp"

namespace focrt::protocol {
namespace {

using test::from_hex;
using test::RecordingHandler;
using test::to_hex;

TEST(ProtocolClient, StopWritesModeZero) {
  FrameWriter w;
  ASSERT_TRUE(add_stop(w));
  EXPECT_EQ(to_hex(w.data()), "010000");
}

TEST(ProtocolClient, BrakeWritesModeFifteen) {
  FrameWriter w;
  ASSERT_TRUE(add_brake(w));
  EXPECT_EQ(to_hex(w.data()), "01000f");
}

TEST(ProtocolClient, CurrentCommandWritesModeNineThenQAndD) {
  FrameWriter w;
  CurrentCommand<double> c;
  c.q_current_A = 1.5;
  c.d_current_A = -0.3;
  CurrentFormat f;
  f.q_current = f.d_current = Resolution::kInt16;
  ASSERT_TRUE(add_current(w, c, f));
  EXPECT_EQ(to_hex(w.data()), "010009061c0f00fdff");  // 1.5 A -> 15, -0.3 A -> -3 at 0.1 A
}

TEST(ProtocolClient, PositionCommandSplitsRunsAtMissingRegistersAndResolutionChanges) {
  FrameWriter w;
  PositionCommand<double> c;
  c.position_rev = 0.5;
  c.velocity_rev_s = 1.0;
  c.maximum_torque_Nm = 2.0;   // 0x025, after a gap
  c.watchdog_timeout_s = 0.1;  // 0x027, after a gap
  PositionFormat f;
  f.position = Resolution::kInt32;
  f.velocity = Resolution::kInt16;
  f.maximum_torque = Resolution::kInt8;
  f.watchdog_timeout = Resolution::kInt16;
  ASSERT_TRUE(add_position(w, c, f));
  ParsedFrame p;
  ASSERT_TRUE(p.parse(w.data()).ok());
  const auto ops = p.operations();
  ASSERT_EQ(ops.size(), 5u);
  EXPECT_EQ(ops[0].start, reg::kMode);
  EXPECT_EQ(ops[1].start, reg::kCommandPosition);
  EXPECT_EQ(ops[1].type, ValueType::kInt32);
  EXPECT_EQ(p.value(ops[1], 0).integer, 50000);  // 0.5 rev / 0.00001
  EXPECT_EQ(ops[2].start, reg::kCommandVelocity);
  EXPECT_EQ(p.value(ops[2], 0).integer, 4000);  // 1 rev/s / 0.00025
  EXPECT_EQ(ops[3].start, reg::kCommandMaximumTorque);
  EXPECT_EQ(p.value(ops[3], 0).integer, 4);  // 2 N·m / 0.5
  EXPECT_EQ(ops[4].start, reg::kCommandTimeout);
  EXPECT_EQ(p.value(ops[4], 0).integer, 100);  // 0.1 s / 0.001
}

TEST(ProtocolClient, NanFieldIsSentAsTheNotSetCode) {
  FrameWriter w;
  PositionCommand<double> c;
  c.position_rev = std::numeric_limits<double>::quiet_NaN();
  PositionFormat f;
  f.position = Resolution::kInt16;
  ASSERT_TRUE(add_position(w, c, f));
  EXPECT_EQ(to_hex(w.data()), "01000a05200080");  // -32768
}

TEST(ProtocolClient, BuilderThatDoesNotFitLeavesTheFrameUntouched) {
  FrameWriter w;
  const std::vector<Value> filler(14, Value::float32(0.0f));
  ASSERT_TRUE(w.add_values(BlockKind::kWrite, 0x40, filler));  // 59 bytes
  PositionCommand<double> c;
  c.position_rev = 1.0;
  c.velocity_rev_s = 0.0;
  const std::size_t before = w.size();
  EXPECT_FALSE(add_position(w, c));
  EXPECT_EQ(w.size(), before);
}

TEST(ProtocolClient, FullFloatPositionCommandAndDefaultQueryFitOneFrame) {
  PositionCommand<double> c;
  c.position_rev = 1.0;
  c.velocity_rev_s = 2.0;
  c.feedforward_torque_Nm = 0.1;
  c.kp_scale = 1.0;
  c.kd_scale = 1.0;
  c.maximum_torque_Nm = 3.0;
  c.stop_position_rev = std::numeric_limits<double>::quiet_NaN();
  c.watchdog_timeout_s = 0.2;
  c.velocity_limit_rev_s = 5.0;
  c.accel_limit_rev_s2 = 10.0;
  FrameWriter w;
  ASSERT_TRUE(add_position(w, c));
  ASSERT_TRUE(add_query(w));
  EXPECT_LE(w.size(), 64u);
}

TEST(ProtocolClient, CommandThroughTheServerArrivesWithinOneLsb) {
  RecordingHandler h;
  RegisterServer<RecordingHandler, double> s(h, 3);
  PositionCommand<double> c;
  c.position_rev = -1.23456;
  c.velocity_rev_s = 0.4321;
  c.kp_scale = 0.7;
  PositionFormat f;
  f.position = Resolution::kInt32;
  f.velocity = Resolution::kInt32;
  f.kp_scale = Resolution::kInt16;
  FrameWriter w;
  ASSERT_TRUE(add_position(w, c, f));
  (void)s.serve(make_can_id({0, 3, false, 0}), w.finish());
  ASSERT_EQ(h.writes.size(), 4u);
  EXPECT_NEAR(h.writes[1].second, -1.23456, 0.00001);
  EXPECT_NEAR(h.writes[2].second, 0.4321, 0.00001);
  EXPECT_NEAR(h.writes[3].second, 0.7, 1.0 / 32767.0);
}

TEST(ProtocolClient, QueryRepliesFillTheServoState) {
  RecordingHandler h;
  h.telemetry = {{reg::kMode, 10.0},   {reg::kPosition, 0.25},         {reg::kVelocity, -2.0},
                 {reg::kTorque, 0.75}, {reg::kQCurrent, 3.5},          {reg::kDCurrent, -0.5},
                 {reg::kPower, 120.0}, {reg::kVoltage, 24.5},          {reg::kTemperature, 41.0},
                 {reg::kFault, 0.0},   {reg::kTrajectoryComplete, 1.0}};
  RegisterServer<RecordingHandler, double> s(h, 1);
  QueryFormat q;
  q.q_current = q.d_current = Resolution::kInt16;
  q.power = Resolution::kInt16;
  q.trajectory_complete = Resolution::kInt8;
  FrameWriter w;
  ASSERT_TRUE(add_query(w, q));
  const ServeResult r = s.serve(0x8001, w.finish());
  ServoState<double> st;
  ASSERT_TRUE(parse_servo_reply(r.reply, st).ok());
  EXPECT_EQ(st.mode, 10);
  EXPECT_FLOAT_EQ(static_cast<float>(st.position_rev), 0.25f);
  EXPECT_FLOAT_EQ(static_cast<float>(st.velocity_rev_s), -2.0f);
  EXPECT_NEAR(st.q_current_A, 3.5, 0.1);
  EXPECT_NEAR(st.d_current_A, -0.5, 0.1);
  EXPECT_NEAR(st.power_W, 120.0, 0.05);
  EXPECT_NEAR(st.voltage_V, 24.5, 0.5);
  EXPECT_NEAR(st.temperature_C, 41.0, 1.0);
  EXPECT_EQ(st.fault, 0);
  EXPECT_EQ(st.trajectory_complete, 1);
  EXPECT_TRUE(std::isnan(st.abs_position_rev));
  EXPECT_EQ(st.read_errors, 0);
}

TEST(ProtocolClient, MalformedReplyLeavesTheStateUntouched) {
  ServoState<double> st;
  EXPECT_FALSE(parse_servo_reply(from_hex("2404000a00"), st).ok());
  EXPECT_FALSE(st.mode.has_value());
  EXPECT_TRUE(std::isnan(st.position_rev));
}

TEST(ProtocolDiagnostic, LongTextIsSplitAcrossFramesAndReassembles) {
  std::string text;
  for (int i = 0; i < 150; ++i) text.push_back(static_cast<char>('a' + i % 26));
  std::string reassembled;
  std::size_t sent = 0;
  int frames = 0;
  while (sent < text.size()) {
    FrameWriter w;
    const std::size_t n = add_diagnostic_write(w, 1, text_bytes(text.data() + sent, text.size() - sent));
    ASSERT_GT(n, 0u);
    sent += n;
    ++frames;
    ParsedFrame f;
    ASSERT_TRUE(f.parse(w.finish()).ok());
    ASSERT_EQ(f.operations().size(), 1u);
    const auto bytes = f.stream_bytes(f.operations()[0]);
    reassembled.append(bytes.begin(), bytes.end());
  }
  EXPECT_EQ(reassembled, text);
  EXPECT_EQ(frames, 3);  // 61 + 61 + 28
}

}  // namespace
}  // namespace focrt::protocol
