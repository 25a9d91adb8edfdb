// The bounds every command from the bus is held to before it may reach the servo, derived from the
// servo's configuration: currents within servo.peak_current_A, torques within what that current makes
// through the torque constant, dq voltages within servo.max_voltage, velocities within servo.max_velocity,
// kp/kd scales within [0, 1]. Ceilings a client asks for above these are clamped (the request "as much as
// you can" is honoured with what the configuration allows); values that have no safe meaning (negative
// ceilings or scales, NaN where NaN is not "unset") are rejected by the register handler. Not RT.
#pragma once

#include <algorithm>
#include <cmath>

#include "focrt/foc/motor_constants.hpp"
#include "focrt/fw/config.hpp"

namespace focrt::fw::can {

template <typename T>
struct CommandLimits {
  T max_current_A = T(0);       // |i_d|, |i_q| commands
  T max_torque_Nm = T(0);       // feed-forward and maximum torque
  T max_voltage_V = T(0);       // |v_d|, |v_q| in voltage-dq mode
  T max_velocity_rev_s = T(0);  // velocity command and velocity limit
  T max_scale = T(1);           // kp_scale, kd_scale: the configured gains are the ceiling
};

// Not RT.
template <typename T>
[[nodiscard]] CommandLimits<T> command_limits(const ServoConfig<T>& c) {
  CommandLimits<T> l;
  const int pole_pairs = c.motor_poles / 2 > 0 ? c.motor_poles / 2 : 1;
  const T kt = foc::torque_constant_Nm_A(pole_pairs, foc::flux_linkage_from_kv(c.motor_kv_rpm_V, pole_pairs));
  l.max_current_A = c.peak_current_A;
  l.max_torque_Nm = c.peak_current_A * kt;
  l.max_voltage_V = c.max_voltage_V;
  l.max_velocity_rev_s = c.max_velocity_rev_s;
  return l;
}

// Symmetric clamp of a finite value.
template <typename T>
[[nodiscard]] T clamp_magnitude(T v, T limit) {
  return std::clamp(v, -limit, limit);
}

}  // namespace focrt::fw::can
