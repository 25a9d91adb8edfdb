// The firmware register map as the bus sees it: frames in, the servo's command and the reply out. The
// controller is the real SIL firmware (SimulatedController); expected values come from the moteus
// documentation and from the motor's constants computed here.
#include <gtest/gtest.h>

#include <cmath>

#include "fw_can_test_util.hpp"

using namespace fwcan_test;
using focrt::fw::Mode;
namespace reg = protocol::reg;
namespace err = protocol::register_error;

namespace {

struct Written {
  std::uint32_t reg;
  std::uint32_t error;
};

std::vector<Written> write_errors(const focrt::can::Frame& reply) {
  protocol::ParsedFrame p;
  EXPECT_TRUE(p.parse(reply.payload()).ok());
  std::vector<Written> out;
  for (const auto& op : p.operations()) {
    if (op.kind == protocol::OpKind::kWriteError) out.push_back({op.start, op.count});
  }
  return out;
}

std::optional<double> reply_value(const focrt::can::Frame& reply, std::uint32_t r) {
  protocol::ParsedFrame p;
  if (!p.parse(reply.payload()).ok()) return std::nullopt;
  return protocol::find_reply_value<double>(p, r);
}

protocol::FrameWriter float_write(std::uint16_t r, float v, bool with_mode = false,
                                  Mode mode = Mode::kPosition) {
  protocol::FrameWriter w;
  if (with_mode) {
    EXPECT_TRUE(w.add_value(protocol::BlockKind::kWrite, reg::kMode,
                            protocol::Value::int8(static_cast<std::int8_t>(mode))));
  }
  EXPECT_TRUE(w.add_value(protocol::BlockKind::kWrite, r, protocol::Value::float32(v)));
  return w;
}

double max_torque_Nm(const Controller& c) {
  const auto& cfg = const_cast<Controller&>(c).sil().servo().config();
  return static_cast<double>(cfg.peak_current_A) * kt_from_kv(static_cast<double>(cfg.motor_kv_rpm_V));
}

protocol::PositionCommand<double> position_to(double rev) {
  protocol::PositionCommand<double> pc;
  pc.position_rev = rev;
  return pc;
}

}  // namespace

TEST(FwCanRegisters, ModeWriteResetsTheCommandToDefaults) {
  Controller c(x4114_config());
  protocol::FrameWriter w;
  protocol::PositionCommand<double> pc;
  pc.position_rev = 0.1;
  pc.kp_scale = 0.3;
  pc.kd_scale = 0.4;
  pc.maximum_torque_Nm = 0.5;
  pc.feedforward_torque_Nm = 0.2;
  ASSERT_TRUE(protocol::add_position(w, pc));
  ASSERT_FALSE(send(c, 0x0001, w));
  EXPECT_FLOAT_EQ(c.node().registers().command().kp_scale, 0.3f);

  // A second position command that names only the position: everything else is back to its default.
  protocol::FrameWriter w2;
  protocol::PositionCommand<double> only;
  only.position_rev = 0.2;
  ASSERT_TRUE(protocol::add_position(w2, only));
  ASSERT_FALSE(send(c, 0x0001, w2));
  const auto& cmd = c.node().registers().command();
  EXPECT_EQ(cmd.mode, Mode::kPosition);
  EXPECT_FLOAT_EQ(cmd.position_rev, 0.2f);
  EXPECT_EQ(cmd.kp_scale, 1.0f);
  EXPECT_EQ(cmd.kd_scale, 1.0f);
  EXPECT_EQ(cmd.feedforward_Nm, 0.0f);
  EXPECT_TRUE(std::isnan(cmd.max_torque_Nm));
}

TEST(FwCanRegisters, WritesWithoutAModeWriteKeepTheRestOfTheCommand) {
  Controller c(x4114_config());
  protocol::FrameWriter w;
  protocol::PositionCommand<double> pc;
  pc.position_rev = 0.1;
  pc.kp_scale = 0.3;
  ASSERT_TRUE(protocol::add_position(w, pc));
  ASSERT_FALSE(send(c, 0x0001, w));
  ASSERT_FALSE(send(c, 0x0001, float_write(reg::kCommandPosition, 0.25f)));
  EXPECT_FLOAT_EQ(c.node().registers().command().position_rev, 0.25f);
  EXPECT_FLOAT_EQ(c.node().registers().command().kp_scale, 0.3f);
}

TEST(FwCanRegisters, RepliesOnlyWhenTheReplyBitIsSet) {
  Controller c(x4114_config());
  c.advance(0.001);  // a few ISR periods so the servo has published its status
  protocol::FrameWriter q;
  ASSERT_TRUE(protocol::add_query(q));
  EXPECT_FALSE(send(c, 0x0001, q));
  const auto reply = send(c, 0x8001, q);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->id, 0x0100u);  // from 1 to 0
  protocol::ServoState<double> s;
  ASSERT_TRUE(protocol::parse_servo_reply(reply->payload(), s).ok());
  ASSERT_TRUE(s.mode);
  EXPECT_EQ(*s.mode, 0);
  EXPECT_NEAR(s.voltage_V, 24.0, 0.5);  // int8 voltage, 0.5 V per LSB
}

TEST(FwCanRegisters, ReplySwapsSourceAndDestinationAndKeepsThePrefix) {
  Controller c(x4114_config(3));
  protocol::FrameWriter q;
  ASSERT_TRUE(protocol::add_query(q));
  const std::uint32_t request = protocol::make_can_id({0x25, 3, true, 0x0abc});
  const auto reply = send(c, request, q);
  ASSERT_TRUE(reply);
  const auto f = protocol::parse_can_id(reply->id);
  EXPECT_EQ(f.source, 3);
  EXPECT_EQ(f.destination, 0x25);
  EXPECT_FALSE(f.reply_requested);
  EXPECT_EQ(f.prefix, 0x0abc);
  EXPECT_TRUE(reply->extended);
}

// The reply's frame format is what moteus firmware sends (fdcan_micro_server / fdcan.cc): an id that fits
// 11 bits goes out as a standard id whatever the request used, a classic request whose reply fits 8 bytes
// gets a classic reply, and bit-rate switching follows the request.
TEST(FwCanRegisters, ReplyFrameFormatIsTheOneMoteusSends) {
  Controller c(x4114_config(1));
  // Read mode (int8, 1 register): the reply 21 00 <mode> is 3 bytes.
  const std::uint8_t read_mode[] = {0x11, 0x00};
  auto request = frame_of(0x8001, read_mode);  // 0x8001 needs 29 bits: extended
  ASSERT_TRUE(request.extended);
  request.fd = false;
  request.brs = false;
  auto reply = c.on_frame(request);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->id, 0x100u);
  EXPECT_FALSE(reply->extended);  // 0x100 fits 11 bits
  EXPECT_FALSE(reply->fd);        // classic request, 3-byte reply
  EXPECT_FALSE(reply->brs);
  EXPECT_EQ(reply->len, 3);

  request.fd = true;
  request.brs = true;
  reply = c.on_frame(request);
  ASSERT_TRUE(reply);
  EXPECT_TRUE(reply->fd);
  EXPECT_TRUE(reply->brs);
  request.brs = false;
  reply = c.on_frame(request);
  ASSERT_TRUE(reply);
  EXPECT_TRUE(reply->fd);
  EXPECT_FALSE(reply->brs);

  // A classic request whose reply needs more than 8 bytes: position, velocity and torque as floats
  // (0x1F: read 3 floats from register 0x001) come back as 2F 01 + 12 bytes, in CAN-FD.
  const std::uint8_t read_three_floats[] = {0x1F, 0x01};
  auto classic = frame_of(0x8001, read_three_floats);
  classic.fd = false;
  classic.brs = false;
  reply = c.on_frame(classic);
  ASSERT_TRUE(reply);
  EXPECT_GE(reply->len, 14);
  EXPECT_TRUE(reply->fd);
  EXPECT_FALSE(reply->brs);

  // Controller 8 answers from 0x800, which needs 12 bits: an extended id.
  Controller c8(x4114_config(8));
  reply = c8.on_frame(frame_of(0x8008, read_mode));
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->id, 0x800u);
  EXPECT_TRUE(reply->extended);
}

TEST(FwCanRegisters, FramesForAnotherIdAreIgnored) {
  Controller c(x4114_config(1));
  protocol::FrameWriter w;
  ASSERT_TRUE(protocol::add_position(w, position_to(0.1)));
  protocol::FrameWriter q = w;
  ASSERT_TRUE(protocol::add_query(q));
  EXPECT_FALSE(send(c, 0x8002, q));
  EXPECT_EQ(c.node().registers().commands_published(), 0u);
}

TEST(FwCanRegisters, BroadcastCommandsAreApplied) {
  Controller c(x4114_config(1));
  protocol::FrameWriter w;
  ASSERT_TRUE(protocol::add_position(w, position_to(0.1)));
  (void)send(c, 0x007f, w);
  EXPECT_EQ(c.node().registers().commands_published(), 1u);
}

TEST(FwCanRegisters, UnknownRegisterWriteAnswersWithAWriteError) {
  Controller c(x4114_config());
  const auto reply = send(c, 0x8001, float_write(0x7ff, 1.0f));
  ASSERT_TRUE(reply);
  const auto e = write_errors(*reply);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].reg, 0x7ffu);
  EXPECT_EQ(e[0].error, err::kUnknownRegister);
}

TEST(FwCanRegisters, ReadOnlyRegisterWriteAnswersWithAWriteError) {
  Controller c(x4114_config());
  const auto reply = send(c, 0x8001, float_write(reg::kPosition, 1.0f));
  ASSERT_TRUE(reply);
  const auto e = write_errors(*reply);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].reg, reg::kPosition);
  EXPECT_EQ(e[0].error, err::kNotWritable);
}

TEST(FwCanRegisters, UnknownAndWriteOnlyReadsAnswerWithReadErrors) {
  Controller c(x4114_config());
  protocol::FrameWriter w;
  ASSERT_TRUE(w.add_read(protocol::ValueType::kFloat, 0x7f0, 1));
  ASSERT_TRUE(w.add_read(protocol::ValueType::kFloat, reg::kSetOutputExact, 1));
  const auto reply = send(c, 0x8001, w);
  ASSERT_TRUE(reply);
  protocol::ParsedFrame p;
  ASSERT_TRUE(p.parse(reply->payload()).ok());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> errors;
  for (const auto& op : p.operations()) {
    if (op.kind == protocol::OpKind::kReadError) errors.emplace_back(op.start, op.count);
  }
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0], std::make_pair(std::uint32_t{0x7f0}, err::kUnknownRegister));
  EXPECT_EQ(errors[1], std::make_pair(std::uint32_t{reg::kSetOutputExact}, err::kNotReadable));
}

TEST(FwCanRegisters, ModesTheServoCannotBeCommandedIntoAreRejected) {
  Controller c(x4114_config());
  for (const int m : {1, 2, 5, 7, 11, 13, 14, 16, 100}) {
    protocol::FrameWriter w;
    ASSERT_TRUE(w.add_value(protocol::BlockKind::kWrite, reg::kMode,
                            protocol::Value::int8(static_cast<std::int8_t>(m))));
    const auto reply = send(c, 0x8001, w);
    ASSERT_TRUE(reply) << m;
    const auto e = write_errors(*reply);
    ASSERT_EQ(e.size(), 1u) << m;
    EXPECT_EQ(e[0].error, err::kRejected) << m;
  }
  EXPECT_EQ(c.node().registers().commands_published(), 0u);
}

TEST(FwCanRegisters, MaximumTorqueAboveTheConfiguredLimitIsClamped) {
  Controller c(x4114_config());
  ASSERT_FALSE(send(c, 0x0001, float_write(reg::kCommandMaximumTorque, 1000.0f, true)));
  EXPECT_NEAR(c.node().registers().command().max_torque_Nm, max_torque_Nm(c), 1e-4 * max_torque_Nm(c));
}

TEST(FwCanRegisters, NegativeMaximumTorqueIsRejectedAndNotApplied) {
  Controller c(x4114_config());
  const auto reply = send(c, 0x8001, float_write(reg::kCommandMaximumTorque, -1.0f, true));
  ASSERT_TRUE(reply);
  const auto e = write_errors(*reply);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].error, err::kRejected);
  EXPECT_TRUE(std::isnan(c.node().registers().command().max_torque_Nm));  // the mode write's default
}

TEST(FwCanRegisters, CurrentCommandsAreClampedToThePeakCurrent) {
  Controller c(x4114_config());
  protocol::FrameWriter w;
  ASSERT_TRUE(protocol::add_current(w, protocol::CurrentCommand<double>{-500.0, 3.0}));
  ASSERT_FALSE(send(c, 0x0001, w));
  const float peak = c.sil().servo().config().peak_current_A;
  EXPECT_EQ(c.node().registers().command().mode, Mode::kCurrent);
  EXPECT_EQ(c.node().registers().command().i_q_A, -peak);
  EXPECT_FLOAT_EQ(c.node().registers().command().i_d_A, 3.0f);
}

TEST(FwCanRegisters, NanCurrentIsRejected) {
  Controller c(x4114_config());
  const auto reply = send(c, 0x8001, float_write(reg::kCommandQCurrent, NAN, true, Mode::kCurrent));
  ASSERT_TRUE(reply);
  ASSERT_EQ(write_errors(*reply).size(), 1u);
  EXPECT_EQ(c.node().registers().command().i_q_A, 0.0f);
}

TEST(FwCanRegisters, KpScaleAboveOneIsClampedAndNegativeRejected) {
  Controller c(x4114_config());
  ASSERT_FALSE(send(c, 0x0001, float_write(reg::kCommandKpScale, 5.0f, true)));
  EXPECT_EQ(c.node().registers().command().kp_scale, 1.0f);
  const auto reply = send(c, 0x8001, float_write(reg::kCommandKdScale, -0.5f, true));
  ASSERT_TRUE(reply);
  ASSERT_EQ(write_errors(*reply).size(), 1u);
  EXPECT_EQ(c.node().registers().command().kd_scale, 1.0f);
}

TEST(FwCanRegisters, WatchdogTimeoutZeroMeansDefaultAndNanDisables) {
  Controller c(x4114_config());
  ASSERT_FALSE(send(c, 0x0001, float_write(reg::kCommandTimeout, 0.0f, true)));
  EXPECT_LT(c.node().registers().command().watchdog_timeout_s, 0.0f);  // the servo's "use the default"
  ASSERT_FALSE(send(c, 0x0001, float_write(reg::kCommandTimeout, NAN, true)));
  EXPECT_TRUE(std::isnan(c.node().registers().command().watchdog_timeout_s));
  ASSERT_FALSE(send(c, 0x0001, float_write(reg::kCommandTimeout, 0.25f, true)));
  EXPECT_FLOAT_EQ(c.node().registers().command().watchdog_timeout_s, 0.25f);
}

TEST(FwCanRegisters, UnsupportedCommandFeaturesAreRefusedUnlessUnset) {
  Controller c(x4114_config());
  auto reply = send(c, 0x8001, float_write(reg::kCommandStopPosition, 0.5f, true));
  ASSERT_TRUE(reply);
  ASSERT_EQ(write_errors(*reply).size(), 1u);
  EXPECT_EQ(write_errors(*reply)[0].error, err::kUnsupported);
  EXPECT_FALSE(send(c, 0x8001, float_write(reg::kCommandStopPosition, NAN, true)));  // NaN = not set: fine
}

TEST(FwCanRegisters, AFrameOfReadsOnlyIsNotACommand) {
  Controller c(x4114_config());
  protocol::FrameWriter q;
  ASSERT_TRUE(protocol::add_query(q));
  (void)send(c, 0x8001, q);
  EXPECT_EQ(c.node().registers().commands_published(), 0u);
}

TEST(FwCanRegisters, CommandRegistersReadBackWhatWasWrittenInTheSameFrame) {
  Controller c(x4114_config());
  protocol::FrameWriter w = float_write(reg::kCommandFeedforwardTorque, 0.25f, true);
  ASSERT_TRUE(w.add_read(protocol::ValueType::kFloat, reg::kCommandFeedforwardTorque, 1));
  const auto reply = send(c, 0x8001, w);
  ASSERT_TRUE(reply);
  EXPECT_DOUBLE_EQ(*reply_value(*reply, reg::kCommandFeedforwardTorque), 0.25);
}

TEST(FwCanRegisters, IdentificationRegistersAnswer) {
  Controller c(x4114_config(9));
  protocol::FrameWriter w;
  ASSERT_TRUE(w.add_read(protocol::ValueType::kInt32, reg::kModelNumber, 3));
  ASSERT_TRUE(w.add_read(protocol::ValueType::kInt8, reg::kMultiplexId, 1));
  const auto reply = send(c, 0x8009, w);
  ASSERT_TRUE(reply);
  EXPECT_EQ(*reply_value(*reply, reg::kRegisterMapVersion), 5.0);
  EXPECT_EQ(*reply_value(*reply, reg::kMultiplexId), 9.0);
}

TEST(FwCanRegisters, MalformedFramesChangeNothing) {
  Controller c(x4114_config());
  // mode write then a float write whose value runs past the end of the frame.
  const std::uint8_t bad[] = {0x01, 0x00, 0x0a, 0x0d, 0x20, 0x00, 0x00};
  EXPECT_FALSE(c.on_frame(frame_of(0x8001, bad)));
  EXPECT_EQ(c.node().registers().commands_published(), 0u);
  EXPECT_FALSE(c.last_result().parse.ok());
}

TEST(FwCanRegisters, ADoubleControllerServesTheSameMap) {
  focrt::fw::can::host::SimulatedController<double> c(
      focrt::fw::can::host::controller_config_for<double>(1, focrt::motor::x4114_class<double>()));
  c.advance(0.001);
  protocol::FrameWriter w;
  ASSERT_TRUE(protocol::add_current(w, protocol::CurrentCommand<double>{1.0, 0.0}));
  ASSERT_TRUE(protocol::add_query(w));
  const auto bytes = w.finish();
  const auto reply = c.on_frame(frame_of(0x8001, bytes));
  ASSERT_TRUE(reply);
  protocol::ServoState<double> s;
  ASSERT_TRUE(protocol::parse_servo_reply(reply->payload(), s).ok());
  EXPECT_EQ(*s.mode, 0);  // the reply reflects the status before the ISR took the new command
  c.advance(0.001);
  EXPECT_EQ(c.status().mode, Mode::kCurrent);
  EXPECT_EQ(c.node().registers().command().i_q_A, 1.0);
}
