// The rigid two-link leg of sim_leg.yaml: a hip joint (q1) and a knee joint (q2) in the sagittal plane of
// the hip frame (x forward, z up), point masses m1 at the knee and m2 at the foot, gravity along −z. q1 is
// the thigh's angle from straight down, positive swinging the foot towards +x; q2 is the shank's angle
// relative to the thigh, same sense. So the foot is at
//   x = l1 sin q1 + l2 sin(q1 + q2),   z = −l1 cos q1 − l2 cos(q1 + q2)
// and q = 0 hangs straight down (a stable equilibrium). Lagrangian dynamics
//   M(q) q̈ + c(q, q̇) + g(q) = τ,
//   M11 = m1 l1² + m2 (l1² + l2² + 2 l1 l2 cos q2),  M12 = M21 = m2 (l2² + l1 l2 cos q2),  M22 = m2 l2²,
//   c1 = −m2 l1 l2 sin q2 (2 q̇1 q̇2 + q̇2²),  c2 = m2 l1 l2 sin q2 q̇1²,
//   g1 = (m1 + m2) g l1 sin q1 + m2 g l2 sin(q1 + q2),  g2 = m2 g l2 sin(q1 + q2).
// The motors' rotors are rigidly geared to the joints, so their reflected inertia J_r·N² is added to the
// diagonal of M, and their friction reflected to the joint is part of τ (see LegMotorSim). Pure math:
// no state beyond the joint state, no allocation.
#pragma once

#include <array>
#include <cmath>

namespace focrt::sim {

struct TwoLinkLegParams {
  std::array<double, 2> link_lengths_m{0.12, 0.12};
  std::array<double, 2> link_masses_kg{0.3, 0.2};
  double gravity_m_s2 = 9.81;
  std::array<double, 2> joint_damping_Nms_rad{0.01, 0.01};
  std::array<double, 2> extra_inertia_kgm2{0.0, 0.0};  // reflected rotor inertia per joint
};

struct LegState {
  std::array<double, 2> q_rad{0.0, 0.0};
  std::array<double, 2> qd_rad_s{0.0, 0.0};
};

struct Vec2 {
  double x = 0.0;
  double z = 0.0;
};

class TwoLinkLeg {
 public:
  explicit TwoLinkLeg(const TwoLinkLegParams& p) : p_(p) {}
  const TwoLinkLegParams& params() const { return p_; }

  [[nodiscard]] Vec2 foot_position_m(const std::array<double, 2>& q) const {
    const double l1 = p_.link_lengths_m[0], l2 = p_.link_lengths_m[1];
    return {l1 * std::sin(q[0]) + l2 * std::sin(q[0] + q[1]),
            -l1 * std::cos(q[0]) - l2 * std::cos(q[0] + q[1])};
  }

  // Mass matrix including the reflected rotor inertia.
  [[nodiscard]] std::array<double, 3> mass_matrix(const std::array<double, 2>& q) const {  // M11, M12, M22
    const double l1 = p_.link_lengths_m[0], l2 = p_.link_lengths_m[1];
    const double m1 = p_.link_masses_kg[0], m2 = p_.link_masses_kg[1];
    const double c2 = std::cos(q[1]);
    return {m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2) + p_.extra_inertia_kgm2[0],
            m2 * (l2 * l2 + l1 * l2 * c2), m2 * l2 * l2 + p_.extra_inertia_kgm2[1]};
  }

  [[nodiscard]] std::array<double, 2> gravity_torque_Nm(const std::array<double, 2>& q) const {
    const double l1 = p_.link_lengths_m[0], l2 = p_.link_lengths_m[1];
    const double m1 = p_.link_masses_kg[0], m2 = p_.link_masses_kg[1], g = p_.gravity_m_s2;
    const double s12 = std::sin(q[0] + q[1]);
    return {(m1 + m2) * g * l1 * std::sin(q[0]) + m2 * g * l2 * s12, m2 * g * l2 * s12};
  }

  // Total mechanical energy (kinetic with the reflected inertia + potential, zero with the leg straight
  // down): the tests check it against the work of the joint torques.
  [[nodiscard]] double energy_J(const LegState& s) const {
    const auto m = mass_matrix(s.q_rad);
    const double w1 = s.qd_rad_s[0], w2 = s.qd_rad_s[1];
    const double kinetic = 0.5 * (m[0] * w1 * w1 + 2.0 * m[1] * w1 * w2 + m[2] * w2 * w2);
    const double l1 = p_.link_lengths_m[0], l2 = p_.link_lengths_m[1];
    const double m1 = p_.link_masses_kg[0], m2 = p_.link_masses_kg[1], g = p_.gravity_m_s2;
    const double z1 = -l1 * std::cos(s.q_rad[0]);
    const double z2 = foot_position_m(s.q_rad).z;
    return kinetic + m1 * g * (z1 + l1) + m2 * g * (z2 + l1 + l2);
  }

  // q̈ for joint torques tau (external to the leg: motors, plus anything else the caller adds), with the
  // joint damping.
  [[nodiscard]] std::array<double, 2> acceleration(const LegState& s,
                                                   const std::array<double, 2>& tau) const {
    const double l1 = p_.link_lengths_m[0], l2 = p_.link_lengths_m[1];
    const double m2 = p_.link_masses_kg[1];
    const double h = m2 * l1 * l2 * std::sin(s.q_rad[1]);
    const double w1 = s.qd_rad_s[0], w2 = s.qd_rad_s[1];
    const std::array<double, 2> c{-h * (2.0 * w1 * w2 + w2 * w2), h * w1 * w1};
    const auto g = gravity_torque_Nm(s.q_rad);
    const double r1 = tau[0] - c[0] - g[0] - p_.joint_damping_Nms_rad[0] * w1;
    const double r2 = tau[1] - c[1] - g[1] - p_.joint_damping_Nms_rad[1] * w2;
    const auto m = mass_matrix(s.q_rad);
    const double det = m[0] * m[2] - m[1] * m[1];
    return {(m[2] * r1 - m[1] * r2) / det, (m[0] * r2 - m[1] * r1) / det};
  }

  // One classical RK4 step of dt with the torque function tau(state) (evaluated at every stage).
  template <class TauFn>
  void rk4_step(LegState& s, double dt, TauFn&& tau) const {
    auto f = [&](const LegState& x) {
      const auto a = acceleration(x, tau(x));
      return LegState{{x.qd_rad_s[0], x.qd_rad_s[1]}, {a[0], a[1]}};
    };
    auto add = [](const LegState& x, const LegState& k, double h) {
      return LegState{{x.q_rad[0] + h * k.q_rad[0], x.q_rad[1] + h * k.q_rad[1]},
                      {x.qd_rad_s[0] + h * k.qd_rad_s[0], x.qd_rad_s[1] + h * k.qd_rad_s[1]}};
    };
    const LegState k1 = f(s);
    const LegState k2 = f(add(s, k1, 0.5 * dt));
    const LegState k3 = f(add(s, k2, 0.5 * dt));
    const LegState k4 = f(add(s, k3, dt));
    for (int j = 0; j < 2; ++j) {
      s.q_rad[j] += dt / 6.0 * (k1.q_rad[j] + 2.0 * k2.q_rad[j] + 2.0 * k3.q_rad[j] + k4.q_rad[j]);
      s.qd_rad_s[j] +=
          dt / 6.0 * (k1.qd_rad_s[j] + 2.0 * k2.qd_rad_s[j] + 2.0 * k3.qd_rad_s[j] + k4.qd_rad_s[j]);
    }
  }

 private:
  TwoLinkLegParams p_;
};

}  // namespace focrt::sim
