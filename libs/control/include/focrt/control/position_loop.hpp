// The seed's section 9 outer loop: a proportional position controller with velocity feed-forward that
// produces the speed loop's setpoint, omega_ref = Kp_pos (theta_ref - theta) + Kff dtheta_ref/dt, clamped
// to +-velocity_limit. It feeds a speed PI (velocity_pi.hpp) in a cascade. The firmware's own position
// mode uses the moteus combined torque law (position_law.hpp) instead; this cascade is the classical
// alternative the seed describes, kept for hosts and tests. Runs in the ISR; never returns a value outside
// +-velocity_limit and never NaN for finite inputs.
#pragma once

#include <cmath>

#include "focrt/control/scalar.hpp"

namespace focrt::control {

template <typename T>
struct PositionLoopGains {
  T kp_pos_1_s = T(0);            // (rev/s) per rev of position error
  T kff = T(1);                   // velocity feed-forward factor, 1 = full feed-forward
  T velocity_limit_rev_s = T(0);  // |omega_ref| bound; 0 or NaN = unbounded
};

// RT: one step. reference_velocity_rev_s is dtheta_ref/dt (e.g. from the trajectory limiter).
template <typename T>
[[nodiscard]] inline T isr_position_loop(const PositionLoopGains<T>& g, T reference_rev,
                                         T reference_velocity_rev_s, T position_rev) {
  const T omega_ref = g.kp_pos_1_s * (reference_rev - position_rev) + g.kff * reference_velocity_rev_s;
  const T limit = g.velocity_limit_rev_s;
  if (limit > T(0)) return max_of(-limit, min_of(limit, omega_ref));
  return omega_ref;
}

}  // namespace focrt::control
