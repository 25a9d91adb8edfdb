// The two-link leg model against independent computations written here: potential energy from the
// geometry, kinetic energy from the point masses' velocities.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "focrt/sim/two_link_leg.hpp"

namespace fs = focrt::sim;

namespace {

constexpr double kL1 = 0.12, kL2 = 0.10, kM1 = 0.3, kM2 = 0.2, kG = 9.81;

fs::TwoLinkLegParams params() {
  fs::TwoLinkLegParams p;
  p.link_lengths_m = {kL1, kL2};
  p.link_masses_kg = {kM1, kM2};
  p.gravity_m_s2 = kG;
  p.joint_damping_Nms_rad = {0.0, 0.0};
  return p;
}

// Knee and foot from the geometry (thigh and shank angles from straight down).
std::array<double, 4> points(double q1, double q2) {
  const double kx = kL1 * std::sin(q1), kz = -kL1 * std::cos(q1);
  return {kx, kz, kx + kL2 * std::sin(q1 + q2), kz - kL2 * std::cos(q1 + q2)};
}

double potential(double q1, double q2) {
  const auto p = points(q1, q2);
  return kM1 * kG * p[1] + kM2 * kG * p[3];
}

double kinetic(const fs::LegState& s) {
  const double q1 = s.q_rad[0], q12 = s.q_rad[0] + s.q_rad[1];
  const double w1 = s.qd_rad_s[0], w12 = s.qd_rad_s[0] + s.qd_rad_s[1];
  const double vkx = kL1 * std::cos(q1) * w1, vkz = kL1 * std::sin(q1) * w1;
  const double vfx = vkx + kL2 * std::cos(q12) * w12, vfz = vkz + kL2 * std::sin(q12) * w12;
  return 0.5 * kM1 * (vkx * vkx + vkz * vkz) + 0.5 * kM2 * (vfx * vfx + vfz * vfz);
}

}  // namespace

TEST(TwoLinkLeg, FootPositionFollowsTheGeometry) {
  const fs::TwoLinkLeg leg(params());
  const auto f = leg.foot_position_m({0.4, -0.9});
  const auto p = points(0.4, -0.9);
  EXPECT_NEAR(f.x, p[2], 1e-15);
  EXPECT_NEAR(f.z, p[3], 1e-15);
  EXPECT_NEAR(leg.foot_position_m({0.0, 0.0}).z, -(kL1 + kL2), 1e-15);
}

TEST(TwoLinkLeg, GravityTorqueIsTheGradientOfThePotentialEnergy) {
  const fs::TwoLinkLeg leg(params());
  const double h = 1e-6;
  for (const auto& q : {std::array<double, 2>{0.3, -0.7}, {-1.2, 0.4}, {2.0, 1.5}}) {
    const auto g = leg.gravity_torque_Nm(q);
    EXPECT_NEAR(g[0], (potential(q[0] + h, q[1]) - potential(q[0] - h, q[1])) / (2 * h), 1e-7);
    EXPECT_NEAR(g[1], (potential(q[0], q[1] + h) - potential(q[0], q[1] - h)) / (2 * h), 1e-7);
  }
}

TEST(TwoLinkLeg, FreeSwingWithoutDampingConservesEnergy) {
  const fs::TwoLinkLeg leg(params());
  fs::LegState s;
  s.q_rad = {0.8, -0.5};
  const double e0 = kinetic(s) + potential(s.q_rad[0], s.q_rad[1]);
  for (int k = 0; k < 40000; ++k)
    leg.rk4_step(s, 25e-6, [](const fs::LegState&) { return std::array<double, 2>{}; });
  const double e1 = kinetic(s) + potential(s.q_rad[0], s.q_rad[1]);
  EXPECT_GT(std::fabs(s.qd_rad_s[0]) + std::fabs(s.qd_rad_s[1]), 0.1);  // it did swing
  EXPECT_NEAR(e1, e0, 1e-7 * std::fabs(e0) + 1e-9);
}

TEST(TwoLinkLeg, TorquesEqualToGravityHoldAnyPose) {
  const fs::TwoLinkLeg leg(params());
  fs::LegState s;
  s.q_rad = {0.5, -1.1};
  const double h = 1e-6;
  const std::array<double, 2> tau{(potential(0.5 + h, -1.1) - potential(0.5 - h, -1.1)) / (2 * h),
                                  (potential(0.5, -1.1 + h) - potential(0.5, -1.1 - h)) / (2 * h)};
  const auto a = leg.acceleration(s, tau);
  EXPECT_NEAR(a[0], 0.0, 1e-5);
  EXPECT_NEAR(a[1], 0.0, 1e-5);
}

TEST(TwoLinkLeg, ExtraInertiaSlowsTheJointItIsOn) {
  auto p = params();
  p.gravity_m_s2 = 0.0;
  const fs::TwoLinkLeg bare(p);
  p.extra_inertia_kgm2 = {0.01, 0.0};
  const fs::TwoLinkLeg loaded(p);
  fs::LegState s;
  s.q_rad = {0.0, 0.0};  // straight: M11 = (m1 + m2) l1² + m2 (l2² + 2 l1 l2) = kM1 l1² + m2 (l1 + l2)²
  const double m11 = kM1 * kL1 * kL1 + kM2 * (kL1 + kL2) * (kL1 + kL2);
  const double m12 = kM2 * (kL2 * kL2 + kL1 * kL2), m22 = kM2 * kL2 * kL2;
  // Torque on the hip only: q̈ = M⁻¹ [1, 0]ᵀ.
  const auto a0 = bare.acceleration(s, {1.0, 0.0});
  EXPECT_NEAR(a0[0], m22 / (m11 * m22 - m12 * m12), 1e-9);
  const auto a1 = loaded.acceleration(s, {1.0, 0.0});
  EXPECT_NEAR(a1[0], m22 / ((m11 + 0.01) * m22 - m12 * m12), 1e-9);
}
