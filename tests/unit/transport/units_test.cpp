// Joint <-> controller unit conversions against hand computations and power conservation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "focrt/transport/units.hpp"

namespace ft = focrt::transport;

TEST(TransportUnits, JointRadiansBecomeOutputRevolutionsThroughGearAndDirection) {
  const ft::JointMapping m{-1, 9.0};
  // A quarter joint turn through a 9:1 gear is 9/4 output turns, negated by the direction.
  EXPECT_DOUBLE_EQ(ft::motor_rev_from_joint_rad(m, std::numbers::pi / 2.0), -2.25);
  EXPECT_DOUBLE_EQ(ft::joint_rad_from_motor_rev(m, -2.25), std::numbers::pi / 2.0);
}

TEST(TransportUnits, VelocityScalesLikePosition) {
  const ft::JointMapping m{1, 6.0};
  // 1 rad/s at the joint = 6 rad/s at the output = 6/(2π) rev/s.
  EXPECT_NEAR(ft::motor_rev_s_from_joint_rad_s(m, 1.0), 6.0 / (2.0 * std::numbers::pi), 1e-15);
  EXPECT_NEAR(ft::joint_rad_s_from_motor_rev_s(m, 1.0), 2.0 * std::numbers::pi / 6.0, 1e-15);
}

TEST(TransportUnits, TorqueConversionConservesPower) {
  const ft::JointMapping m{-1, 7.5};
  const double tau_joint = 3.0, w_joint = 2.0;  // N m, rad/s
  const double tau_motor = ft::motor_torque_from_joint_Nm(m, tau_joint);
  const double w_motor = 2.0 * std::numbers::pi * ft::motor_rev_s_from_joint_rad_s(m, w_joint);
  EXPECT_NEAR(tau_motor * w_motor, tau_joint * w_joint, 1e-12);
  EXPECT_NEAR(ft::joint_torque_from_motor_Nm(m, tau_motor), tau_joint, 1e-12);
  EXPECT_NEAR(ft::motor_torque_limit_from_joint_Nm(m, 3.0), 0.4, 1e-15);  // a limit keeps its sign
}

TEST(TransportUnits, NotSetStaysNotSet) {
  const ft::JointMapping m{-1, 2.0};
  EXPECT_TRUE(std::isnan(ft::motor_rev_from_joint_rad(m, std::nan(""))));
}
