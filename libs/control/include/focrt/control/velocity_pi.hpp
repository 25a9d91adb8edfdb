// Velocity PI with clamping anti-windup: torque = kp·(ω_cmd − ω) + ∫ki·(ω_cmd − ω), output clamped to
// ±limit, and the integrator frozen while the output is clamped in the direction of the error (seed §9).
// Used where a plain speed loop is wanted (the servo's velocity mode goes through the position law as
// moteus does). Runs in the ISR; never returns a value outside ±limit.
#pragma once

#include <cmath>

#include "focrt/control/scalar.hpp"

namespace focrt::control {

template <typename T>
struct VelocityPiGains {
  T kp = T(0);  // output units per (rev/s)
  T ki = T(0);  // output units per rev
  T limit = T(0);
};

template <typename T>
class VelocityPi {
 public:
  void reset(T integral = T(0)) { integral_ = integral; }
  T integral() const { return integral_; }

  // RT: one step of dt seconds.
  T isr_update(const VelocityPiGains<T>& g, T velocity_cmd, T velocity, T dt_s) {
    const T err = velocity_cmd - velocity;
    const T candidate = integral_ + g.ki * err * dt_s;
    const T p = g.kp * err;
    const T raw = p + candidate;
    const T out = max_of(-g.limit, min_of(g.limit, raw));
    // Integrate only if that does not push further into saturation.
    const bool winding = (raw > g.limit && err > T(0)) || (raw < -g.limit && err < T(0));
    if (!winding) integral_ = max_of(-g.limit, min_of(g.limit, candidate));
    return out;
  }

 private:
  T integral_ = T(0);
};

}  // namespace focrt::control
