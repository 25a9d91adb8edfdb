// Two-link planar leg (hip, knee) in the hip frame: x forward, z up, the foot hanging at negative z. Joint
// angles: q1 = hip angle of the thigh from the downward vertical, q2 = knee angle of the shank relative to
// the thigh, both positive towards +x, so q = (0, 0) is the straight leg hanging down and
//   foot = (l1 sin q1 + l2 sin(q1 + q2),  −l1 cos q1 − l2 cos(q1 + q2)).
// Masses are point masses at the link ends (the knee and the foot), as in the deployment's leg model, so the
// potential energy is V = g (m1 z_knee + m2 z_foot) and the gravity torque is G(q) = ∂V/∂q. Everything is
// Eigen fixed-size and allocation free; these functions are RT-safe. They must never be given a model with
// non-positive link lengths (the deployment schema guarantees lengths ≥ 0.01 m).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <optional>

namespace focrt::robot {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

struct LegModel {
  std::array<double, 2> link_lengths_m{0.12, 0.12};
  std::array<double, 2> link_masses_kg{0.3, 0.2};
  double gravity_m_s2 = 9.81;
};

// RT: foot position [x, z] in the hip frame.
inline Vec2 leg_foot_position(const LegModel& m, const Vec2& q) {
  const double l1 = m.link_lengths_m[0], l2 = m.link_lengths_m[1];
  const double q12 = q(0) + q(1);
  return Vec2(l1 * std::sin(q(0)) + l2 * std::sin(q12), -l1 * std::cos(q(0)) - l2 * std::cos(q12));
}

// RT: knee position [x, z].
inline Vec2 leg_knee_position(const LegModel& m, const Vec2& q) {
  const double l1 = m.link_lengths_m[0];
  return Vec2(l1 * std::sin(q(0)), -l1 * std::cos(q(0)));
}

// RT: J = ∂foot/∂q.
inline Mat2 leg_jacobian(const LegModel& m, const Vec2& q) {
  const double l1 = m.link_lengths_m[0], l2 = m.link_lengths_m[1];
  const double q12 = q(0) + q(1);
  Mat2 j;
  j << l1 * std::cos(q(0)) + l2 * std::cos(q12), l2 * std::cos(q12),  //
      l1 * std::sin(q(0)) + l2 * std::sin(q12), l2 * std::sin(q12);
  return j;
}

// RT: joint torques that hold the leg against gravity (G(q) of M q̈ + C q̇ + G = τ).
inline Vec2 leg_gravity_torque(const LegModel& m, const Vec2& q) {
  const double l1 = m.link_lengths_m[0], l2 = m.link_lengths_m[1];
  const double m1 = m.link_masses_kg[0], m2 = m.link_masses_kg[1];
  const double g = m.gravity_m_s2;
  const double s1 = std::sin(q(0)), s12 = std::sin(q(0) + q(1));
  return Vec2(g * ((m1 + m2) * l1 * s1 + m2 * l2 * s12), g * m2 * l2 * s12);
}

// RT: joint-space mass matrix M(q) of the point-mass leg (used to derive tracking tolerances and for
// feed-forward); M = m1 J_kᵀJ_k + m2 JᵀJ.
inline Mat2 leg_mass_matrix(const LegModel& m, const Vec2& q) {
  const double l1 = m.link_lengths_m[0], l2 = m.link_lengths_m[1];
  const double m1 = m.link_masses_kg[0], m2 = m.link_masses_kg[1];
  const double c2 = std::cos(q(1));
  Mat2 mm;
  mm(0, 0) = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
  mm(0, 1) = m2 * l2 * l2 + m2 * l1 * l2 * c2;
  mm(1, 0) = mm(0, 1);
  mm(1, 1) = m2 * l2 * l2;
  return mm;
}

// RT: joint angles that put the foot at `foot` (nullopt when out of reach). knee_positive picks the branch
// with q2 ≥ 0 (shank rotated forward of the thigh).
inline std::optional<Vec2> leg_inverse_kinematics(const LegModel& m, const Vec2& foot, bool knee_positive) {
  const double l1 = m.link_lengths_m[0], l2 = m.link_lengths_m[1];
  const double r2 = foot.squaredNorm();
  const double c2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (!(c2 >= -1.0 && c2 <= 1.0)) return std::nullopt;
  const double s2 = (knee_positive ? 1.0 : -1.0) * std::sqrt(1.0 - c2 * c2);
  const double q2 = std::atan2(s2, c2);
  // The foot direction from the downward vertical is atan2(x, −z); the thigh leads it by the angle the
  // shank's offset subtends.
  const double q1 = std::atan2(foot(0), -foot(1)) - std::atan2(l2 * s2, l1 + l2 * c2);
  return Vec2(q1, q2);
}

}  // namespace focrt::robot
