// Angle wrapping for electrical and mechanical angles. Pure functions with no state; they must never be
// used to accumulate an angle over a long run (keep an integer turn count beside the wrapped angle instead).
#pragma once

#include <cmath>

#include "focrt/foc/constants.hpp"

namespace focrt::foc {

// Wraps to [-pi, pi).
template <typename T>
[[nodiscard]] inline T wrap_angle_pm_pi_rad(T angle_rad) {
  T wrapped = angle_rad - kTwoPi<T> * std::floor((angle_rad + kPi<T>) / kTwoPi<T>);
  // Rounding can land exactly on +pi (or a hair below -pi) for inputs next to an odd multiple of pi.
  if (wrapped >= kPi<T>) wrapped -= kTwoPi<T>;
  if (wrapped < -kPi<T>) wrapped += kTwoPi<T>;
  return wrapped;
}

// Wraps to [0, 2*pi).
template <typename T>
[[nodiscard]] inline T wrap_angle_2pi_rad(T angle_rad) {
  T wrapped = angle_rad - kTwoPi<T> * std::floor(angle_rad / kTwoPi<T>);
  if (wrapped >= kTwoPi<T>) wrapped -= kTwoPi<T>;
  if (wrapped < T(0)) wrapped += kTwoPi<T>;
  return wrapped;
}

}  // namespace focrt::foc
