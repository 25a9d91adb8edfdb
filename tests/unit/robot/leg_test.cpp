// Two-link leg kinematics and gravity, checked against independent computations: finite differences of the
// forward kinematics and of the potential energy, and the kinetic energy of the point masses.
#include <gtest/gtest.h>

#include <cmath>

#include "focrt/robot/leg.hpp"

namespace fr = focrt::robot;

namespace {

const fr::LegModel kLeg{{0.12, 0.10}, {0.3, 0.2}, 9.81};

double potential(const fr::LegModel& m, const fr::Vec2& q) {
  return m.gravity_m_s2 * (m.link_masses_kg[0] * fr::leg_knee_position(m, q)(1) +
                           m.link_masses_kg[1] * fr::leg_foot_position(m, q)(1));
}

}  // namespace

TEST(RobotLeg, StraightLegHangsDownToTheSumOfTheLinks) {
  const fr::Vec2 foot = fr::leg_foot_position(kLeg, fr::Vec2(0.0, 0.0));
  EXPECT_NEAR(foot(0), 0.0, 1e-15);
  EXPECT_NEAR(foot(1), -0.22, 1e-15);
}

TEST(RobotLeg, JacobianMatchesFiniteDifferencesOfTheForwardKinematics) {
  const fr::Vec2 q(0.4, 0.9);
  const double h = 1e-6;
  const fr::Mat2 j = fr::leg_jacobian(kLeg, q);
  for (int c = 0; c < 2; ++c) {
    fr::Vec2 dq = fr::Vec2::Zero();
    dq(c) = h;
    const fr::Vec2 fd = (fr::leg_foot_position(kLeg, q + dq) - fr::leg_foot_position(kLeg, q - dq)) / (2 * h);
    EXPECT_NEAR(j(0, c), fd(0), 1e-8);
    EXPECT_NEAR(j(1, c), fd(1), 1e-8);
  }
}

TEST(RobotLeg, InverseKinematicsReturnsJointsThatReachTheFootOnTheChosenBranch) {
  const fr::Vec2 target(0.03, -0.18);
  for (bool knee_positive : {true, false}) {
    const auto q = fr::leg_inverse_kinematics(kLeg, target, knee_positive);
    ASSERT_TRUE(q.has_value());
    EXPECT_EQ((*q)(1) >= 0.0, knee_positive);
    EXPECT_NEAR((fr::leg_foot_position(kLeg, *q) - target).norm(), 0.0, 1e-12);
  }
}

TEST(RobotLeg, InverseKinematicsRejectsAFootOutOfReach) {
  EXPECT_FALSE(fr::leg_inverse_kinematics(kLeg, fr::Vec2(0.0, -0.25), true).has_value());
  EXPECT_FALSE(fr::leg_inverse_kinematics(kLeg, fr::Vec2(0.0, -0.01), true).has_value());
}

TEST(RobotLeg, GravityTorqueIsTheGradientOfThePotentialEnergy) {
  const fr::Vec2 q(-0.7, 1.3);
  const double h = 1e-6;
  const fr::Vec2 g = fr::leg_gravity_torque(kLeg, q);
  for (int c = 0; c < 2; ++c) {
    fr::Vec2 dq = fr::Vec2::Zero();
    dq(c) = h;
    EXPECT_NEAR(g(c), (potential(kLeg, q + dq) - potential(kLeg, q - dq)) / (2 * h), 1e-7);
  }
}

TEST(RobotLeg, MassMatrixGivesThePointMassesKineticEnergy) {
  const fr::Vec2 q(0.3, 0.8), qd(1.7, -2.2);
  const double h = 1e-6;
  // Velocities of the knee and foot by finite differences along q̇.
  const fr::Vec2 vk =
      (fr::leg_knee_position(kLeg, q + h * qd) - fr::leg_knee_position(kLeg, q - h * qd)) / (2 * h);
  const fr::Vec2 vf =
      (fr::leg_foot_position(kLeg, q + h * qd) - fr::leg_foot_position(kLeg, q - h * qd)) / (2 * h);
  const double t_points =
      0.5 * (kLeg.link_masses_kg[0] * vk.squaredNorm() + kLeg.link_masses_kg[1] * vf.squaredNorm());
  const double t_matrix = 0.5 * qd.dot(fr::leg_mass_matrix(kLeg, q) * qd);
  EXPECT_NEAR(t_matrix, t_points, 1e-8);
}
