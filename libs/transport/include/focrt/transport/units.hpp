// The one place where host units meet controller units. The host stack (MotorStates, MotorCommands,
// JointCommands) speaks radians, rad/s and N·m at the JOINT, in the joint's sign; a moteus controller speaks
// revolutions, rev/s and N·m at its OUTPUT SHAFT (the rotor, for focrt firmware), in its own sign. The
// deployment gives per motor `direction` (±1, controller output → joint) and `gear_ratio` (controller
// output revolutions per joint revolution). Currents, voltages, temperatures and the dimensionless
// kp/kd scales are controller quantities and are never converted. Nothing else in the tree may scale by
// 2π, the gear ratio or the direction; this header must never grow state.
#pragma once

#include <cmath>
#include <numbers>

namespace focrt::transport {

struct JointMapping {
  int direction = 1;        // +1 or -1
  double gear_ratio = 1.0;  // controller output revolutions per joint revolution (> 0)
};

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Position and velocity: output = direction · gear · joint; the factor 2π turns radians into revolutions.
[[nodiscard]] constexpr double motor_rev_from_joint_rad(const JointMapping& m, double joint_rad) {
  return static_cast<double>(m.direction) * m.gear_ratio * joint_rad / kTwoPi;
}
[[nodiscard]] constexpr double joint_rad_from_motor_rev(const JointMapping& m, double motor_rev) {
  return static_cast<double>(m.direction) * motor_rev * kTwoPi / m.gear_ratio;
}
[[nodiscard]] constexpr double motor_rev_s_from_joint_rad_s(const JointMapping& m, double joint_rad_s) {
  return motor_rev_from_joint_rad(m, joint_rad_s);
}
[[nodiscard]] constexpr double joint_rad_s_from_motor_rev_s(const JointMapping& m, double motor_rev_s) {
  return joint_rad_from_motor_rev(m, motor_rev_s);
}

// Torque: power is conserved through an ideal gear, τ_joint·ω_joint = τ_motor·ω_motor, so the torque
// scales by the inverse of the speed ratio: τ_joint = direction · gear · τ_motor.
[[nodiscard]] constexpr double motor_torque_from_joint_Nm(const JointMapping& m, double joint_Nm) {
  return static_cast<double>(m.direction) * joint_Nm / m.gear_ratio;
}
[[nodiscard]] constexpr double joint_torque_from_motor_Nm(const JointMapping& m, double motor_Nm) {
  return static_cast<double>(m.direction) * m.gear_ratio * motor_Nm;
}
// A torque magnitude (a clamp such as maximum torque): no sign.
[[nodiscard]] constexpr double motor_torque_limit_from_joint_Nm(const JointMapping& m, double joint_Nm) {
  return joint_Nm / m.gear_ratio;
}

}  // namespace focrt::transport
