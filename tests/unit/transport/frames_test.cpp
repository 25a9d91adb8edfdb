// The per-motor cycle frame: what it carries, in which units, and that it fits the compact 32-byte frame.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "focrt/protocol/frame_parser.hpp"
#include "focrt/protocol/registers.hpp"
#include "focrt/transport/frames.hpp"

namespace ft = focrt::transport;
namespace fp = focrt::protocol;
namespace fi = focrt::interfaces;

namespace {

// Value written to `reg` in the frame, decoded independently of the builder.
std::optional<double> written(const focrt::can::Frame& f, std::uint32_t reg) {
  fp::ParsedFrame p;
  if (!p.parse(f.payload()).ok()) return std::nullopt;
  for (const fp::Operation& op : p.operations()) {
    if (op.kind != fp::OpKind::kWrite || reg < op.start || reg - op.start >= op.count) continue;
    return fp::decode_value<double>(fp::scaling_of(reg), p.value(op, reg - op.start));
  }
  return std::nullopt;
}

std::optional<fp::ValueType> written_type(const focrt::can::Frame& f, std::uint32_t reg) {
  fp::ParsedFrame p;
  if (!p.parse(f.payload()).ok()) return std::nullopt;
  for (const fp::Operation& op : p.operations()) {
    if (op.kind == fp::OpKind::kWrite && reg >= op.start && reg - op.start < op.count) return op.type;
  }
  return std::nullopt;
}

int reads(const focrt::can::Frame& f) {
  fp::ParsedFrame p;
  if (!p.parse(f.payload()).ok()) return -1;
  int n = 0;
  for (const fp::Operation& op : p.operations()) {
    if (op.kind == fp::OpKind::kRead) n += static_cast<int>(op.count);
  }
  return n;
}

fi::MotorCommand position_command() {
  fi::MotorCommand c;
  c.id = 3;
  c.mode = fi::MotorMode::kPosition;
  c.position_rad = 0.5;
  c.velocity_rad_s = -1.0;
  c.feedforward_torque_Nm = 0.6;
  c.kp_scale = 0.8;
  c.kd_scale = 0.4;
  c.max_torque_Nm = 1.2;
  c.watchdog_timeout_s = 0.05;
  return c;
}

}  // namespace

TEST(TransportFrames, PositionCommandAndQueryFitOneCompactFrameOf32Bytes) {
  focrt::can::Frame f;
  const auto c = position_command();
  ASSERT_TRUE(ft::build_cycle_frame(&c, {1, 1.0}, 0, 3, ft::compact_wire_format(), f));
  EXPECT_LE(f.len, 32);
  EXPECT_EQ(f.id, 0x8003u);  // host 0 -> servo 3, reply requested
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(written(f, fp::reg::kMode), 10.0);
  EXPECT_EQ(reads(f), 10);  // 0x000..0x005, 0x00a, 0x00d..0x00f
}

TEST(TransportFrames, PositionCommandIsSentInControllerUnits) {
  focrt::can::Frame f;
  const auto c = position_command();
  const ft::JointMapping m{-1, 4.0};
  ASSERT_TRUE(ft::build_cycle_frame(&c, m, 0, 3, ft::compact_wire_format(), f));
  const double two_pi = 2.0 * std::numbers::pi;
  // int16 LSBs: position 1e-4 rev, velocity 2.5e-4 rev/s, torque 0.01 N m, scales 1/32767.
  EXPECT_NEAR(*written(f, fp::reg::kCommandPosition), -4.0 * 0.5 / two_pi, 0.5e-4);
  EXPECT_NEAR(*written(f, fp::reg::kCommandVelocity), 4.0 / two_pi, 1.25e-4);
  EXPECT_NEAR(*written(f, fp::reg::kCommandFeedforwardTorque), -0.6 / 4.0, 0.005);
  EXPECT_NEAR(*written(f, fp::reg::kCommandMaximumTorque), 1.2 / 4.0, 0.005);
  EXPECT_NEAR(*written(f, fp::reg::kCommandKpScale), 0.8, 1.0 / 32767);
  EXPECT_NEAR(*written(f, fp::reg::kCommandKdScale), 0.4, 1.0 / 32767);
  EXPECT_NEAR(*written(f, fp::reg::kCommandTimeout), 0.05, 0.0005);
}

TEST(TransportFrames, QueryOnlyFrameWritesNothing) {
  focrt::can::Frame f;
  ASSERT_TRUE(ft::build_cycle_frame(nullptr, {1, 1.0}, 0, 7, ft::compact_wire_format(), f));
  EXPECT_FALSE(written(f, fp::reg::kMode).has_value());
  EXPECT_EQ(reads(f), 10);
}

TEST(TransportFrames, ScalesAboveOneTravelAsFloatInsteadOfClipping) {
  focrt::can::Frame f;
  auto c = position_command();
  c.kd_scale = 4.0;
  ASSERT_TRUE(ft::build_cycle_frame(&c, {1, 1.0}, 0, 3, ft::compact_wire_format(), f));
  EXPECT_EQ(written_type(f, fp::reg::kCommandKdScale), fp::ValueType::kFloat);
  EXPECT_DOUBLE_EQ(*written(f, fp::reg::kCommandKdScale), 4.0);
}

TEST(TransportFrames, ZeroWatchdogAndMaxTorqueAreLeftToTheFirmwareDefault) {
  focrt::can::Frame f;
  auto c = position_command();
  c.watchdog_timeout_s = 0.0;
  c.max_torque_Nm = 0.0;
  ASSERT_TRUE(ft::build_cycle_frame(&c, {1, 1.0}, 0, 3, ft::compact_wire_format(), f));
  EXPECT_FALSE(written(f, fp::reg::kCommandTimeout).has_value());
  EXPECT_FALSE(written(f, fp::reg::kCommandMaximumTorque).has_value());
}

TEST(TransportFrames, UnsupportedModeFallsBackToQueryOnly) {
  focrt::can::Frame f;
  fi::MotorCommand c;
  c.mode = fi::MotorMode::kPwm;
  EXPECT_FALSE(ft::build_cycle_frame(&c, {1, 1.0}, 0, 3, ft::compact_wire_format(), f));
  EXPECT_FALSE(written(f, fp::reg::kMode).has_value());
  EXPECT_EQ(reads(f), 10);
}

TEST(TransportFrames, CurrentCommandIsNotScaledByTheGear) {
  focrt::can::Frame f;
  fi::MotorCommand c;
  c.mode = fi::MotorMode::kCurrent;
  c.q_current_A = 3.2;
  c.d_current_A = -0.5;
  ASSERT_TRUE(ft::build_cycle_frame(&c, {-1, 5.0}, 0, 3, ft::compact_wire_format(), f));
  EXPECT_NEAR(*written(f, fp::reg::kCommandQCurrent), 3.2, 0.05);
  EXPECT_NEAR(*written(f, fp::reg::kCommandDCurrent), -0.5, 0.05);
}

TEST(TransportFrames, ReplyBecomesJointUnits) {
  // A reply as the firmware would build it: mode 10, position 0.25 rev, velocity 0.5 rev/s, torque 0.2 N m.
  fp::FrameWriter w;
  ASSERT_TRUE(w.add_value(fp::BlockKind::kReply, fp::reg::kMode, fp::Value::int8(10)));
  const std::array<fp::Value, 3> v{fp::Value::float32(0.25f), fp::Value::float32(0.5f),
                                   fp::Value::float32(0.2f)};
  ASSERT_TRUE(w.add_values(fp::BlockKind::kReply, fp::reg::kPosition, v));
  ASSERT_TRUE(w.add_value(fp::BlockKind::kReply, fp::reg::kFault, fp::Value::int8(0)));
  fi::MotorState s;
  ASSERT_TRUE(ft::apply_reply(w.data(), {-1, 2.0}, s));
  EXPECT_EQ(s.mode, fi::MotorMode::kPosition);
  EXPECT_NEAR(s.position_rad, -0.25 * 2.0 * std::numbers::pi / 2.0, 1e-7);
  EXPECT_NEAR(s.velocity_rad_s, -0.5 * 2.0 * std::numbers::pi / 2.0, 1e-7);
  EXPECT_NEAR(s.torque_Nm, -0.2 * 2.0, 1e-7);
}

TEST(TransportFrames, ReplyWithoutModeIsRejected) {
  fp::FrameWriter w;
  ASSERT_TRUE(w.add_value(fp::BlockKind::kReply, fp::reg::kPosition, fp::Value::float32(1.0f)));
  fi::MotorState s;
  s.position_rad = 7.0;
  EXPECT_FALSE(ft::apply_reply(w.data(), {1, 1.0}, s));
  EXPECT_EQ(s.position_rad, 7.0);
}
