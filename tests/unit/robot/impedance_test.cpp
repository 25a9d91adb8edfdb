// The impedance controller against the laws written out here: joint spring-damper, Cartesian
// F = K(xref − x) + D(ẋref − ẋ), τ = JᵀF + G, the start-up move, the joint/motor mapping and the
// position-mode gain scales.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "focrt/robot/impedance.hpp"
#include "test_util.hpp"

namespace fr = focrt::robot;
namespace fi = focrt::interfaces;
using namespace robot_test;  // load, states

TEST(RobotImpedance, JointLawIsSpringDamperAroundTheSineReference) {
  auto d = load("sim_single_motor.yaml");
  d.controller.joint.targets[0].feedforward_torque_Nm = 0.05;
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok()) << c.error();
  const std::int64_t t_ns = 1'250'000'000;  // 1.25 s: a quarter past the sine's period start + 0.25 s
  fi::JointCommands out;
  c->update(states(d, 7, t_ns, {0.1}, {0.3}), out);
  const double t = 1.25, w = 2 * std::numbers::pi / 2.0;
  const double ref = 0.5 * std::sin(w * t), ref_v = 0.5 * w * std::cos(w * t);
  const double expected = 1.0 * (ref - 0.1) + 0.02 * (ref_v - 0.3) + 0.05;
  ASSERT_EQ(out.joint_count, 1u);
  EXPECT_EQ(out.source_seq, 7u);
  EXPECT_EQ(out.source_sample_time_ns, t_ns);
  EXPECT_EQ(out.joints[0].mode, fi::JointCommandMode::kTorque);
  EXPECT_NEAR(out.joints[0].feedforward_torque_Nm, std::clamp(expected, -0.5, 0.5), 1e-9);
}

TEST(RobotImpedance, StatesAndCommandsAreInJointUnitsWhateverTheGearAndDirection) {
  auto d = load("sim_single_motor.yaml");
  d.motors[0].direction = -1;
  d.motors[0].gear_ratio = 6.0;
  d.controller.joint.targets[0].amplitude_rad = 0.0;
  d.controller.joint.targets[0].position_rad = 0.2;
  d.controller.joint.kd_Nms_rad = 0.0;
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok());
  fi::JointCommands out;
  // The transport already converted to joint units (libs/transport/units.hpp): 0.1 rad is the joint angle.
  c->update(states(d, 1, 0, {0.1}), out);
  EXPECT_NEAR(out.joints[0].position_rad, 0.1, 1e-12);
  EXPECT_NEAR(out.joints[0].feedforward_torque_Nm, 1.0 * (0.2 - 0.1), 1e-12);
}

TEST(RobotImpedance, PositionOutputScalesReproduceTheStiffnessWithTheFirmwareGains) {
  auto d = load("sim_single_motor.yaml");
  d.controller.output = focrt::config::CommandOutput::kPosition;
  d.motors[0].gear_ratio = 2.0;
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok()) << c.error();
  fi::JointCommands out;
  c->update(states(d, 1, 0), out);
  // Firmware kp 10 N·m/rev and kd 0.2 N·m·s/rev at the motor are, at the joint, gear²·kp/2π and gear²·kd/2π.
  const double kp_joint = 4.0 * 10.0 / (2 * std::numbers::pi), kd_joint = 4.0 * 0.2 / (2 * std::numbers::pi);
  EXPECT_EQ(out.joints[0].mode, fi::JointCommandMode::kPosition);
  EXPECT_NEAR(out.joints[0].kp_scale * kp_joint, 1.0, 1e-12);
  EXPECT_NEAR(out.joints[0].kd_scale * kd_joint, 0.02, 1e-12);
}

TEST(RobotImpedance, CartesianStartsWithAMoveFromWhereTheLegIs) {
  const auto d = load("sim_leg.yaml");
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok()) << c.error();
  fi::JointCommands out;
  c->update(states(d, 1, 5'000'000'000, {0.2, 0.5}), out);
  // At the first sample the move's reference is where the leg is: only gravity is commanded.
  const fr::Vec2 g = fr::leg_gravity_torque(fr::controller_leg_model(d), fr::Vec2(0.2, 0.5));
  EXPECT_NEAR(out.joints[0].feedforward_torque_Nm, g(0), 1e-9);
  EXPECT_NEAR(out.joints[1].feedforward_torque_Nm, g(1), 1e-9);
}

TEST(RobotImpedance, CartesianLawIsJacobianTransposeOfTheSpringDamperPlusGravity) {
  const auto d = load("sim_leg.yaml");
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok());
  fi::JointCommands out;
  c->update(states(d, 1, 0, {0.3, 0.6}), out);
  const std::int64_t t_ns = 3'300'000'000;  // after the 1 s start-up move
  const fr::Vec2 q(0.25, 0.9), qd(0.4, -0.3);
  c->update(states(d, 2, t_ns, {q(0), q(1)}, {qd(0), qd(1)}), out);
  // Independent: reference circle, finite-difference Jacobian, the law written out.
  const auto& tr = d.controller.cartesian.trajectory;
  const double w = 2 * std::numbers::pi / tr.period_s, t = 3.3;
  const fr::Vec2 xr(tr.center_m[0] + tr.radius_m * std::cos(w * t),
                    tr.center_m[1] + tr.radius_m * std::sin(w * t));
  const fr::Vec2 vr(-tr.radius_m * w * std::sin(w * t), tr.radius_m * w * std::cos(w * t));
  const fr::LegModel m = fr::controller_leg_model(d);
  const double l1 = m.link_lengths_m[0], l2 = m.link_lengths_m[1];
  auto fk = [&](const fr::Vec2& a) {
    return fr::Vec2(l1 * std::sin(a(0)) + l2 * std::sin(a(0) + a(1)),
                    -l1 * std::cos(a(0)) - l2 * std::cos(a(0) + a(1)));
  };
  fr::Mat2 j;
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    fr::Vec2 dq = fr::Vec2::Zero();
    dq(k) = h;
    j.col(k) = (fk(q + dq) - fk(q - dq)) / (2 * h);
  }
  const fr::Vec2 f(300.0 * (xr(0) - fk(q)(0)) + 8.0 * (vr(0) - (j * qd)(0)),
                   300.0 * (xr(1) - fk(q)(1)) + 8.0 * (vr(1) - (j * qd)(1)));
  const double g = 9.81;
  const double g1 = (0.3 + 0.2) * g * l1 * std::sin(q(0)) + 0.2 * g * l2 * std::sin(q(0) + q(1));
  const double g2 = 0.2 * g * l2 * std::sin(q(0) + q(1));
  const fr::Vec2 tau = j.transpose() * f + fr::Vec2(g1, g2);
  EXPECT_NEAR(out.joints[0].feedforward_torque_Nm, std::clamp(tau(0), -1.5, 1.5), 1e-6);
  EXPECT_NEAR(out.joints[1].feedforward_torque_Nm, std::clamp(tau(1), -1.5, 1.5), 1e-6);
}

TEST(RobotImpedance, MissingMotorCommandsNothing) {
  const auto d = load("sim_leg.yaml");
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok());
  auto s = states(d, 1, 0);
  s.motors[1].id = 9;
  fi::JointCommands out;
  c->update(s, out);
  EXPECT_EQ(out.joints[0].mode, fi::JointCommandMode::kNone);
  EXPECT_EQ(out.joints[1].mode, fi::JointCommandMode::kNone);
  EXPECT_EQ(c->missing_motor_cycles(), 1u);
}

TEST(RobotImpedance, CircleReferenceIsContinuousAcrossPeriodsOfTheMonotonicClock) {
  focrt::config::FootTrajectory tr;
  const auto a = fr::foot_reference(tr, 99999.9999999);
  const auto b = fr::foot_reference(tr, 100000.0);
  EXPECT_LT((a.position_m - b.position_m).norm(), 1e-6);
  EXPECT_NEAR((a.position_m - fr::Vec2(tr.center_m[0], tr.center_m[1])).norm(), tr.radius_m, 1e-12);
}
