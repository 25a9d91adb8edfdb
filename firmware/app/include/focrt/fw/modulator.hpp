// The ISR's modulator: space-vector PWM by min/max zero-sequence injection, reduced to what the servo needs
// every period (three duties). It gives the same duties as foc::svpwm_min_max for every vector inside the
// hexagon (tests/unit/firmware checks this) without the sector and on-time diagnostics, which cost the
// Cortex-M4F about a hundred instructions a period. Vectors outside the hexagon are scaled onto it. It must
// never return a duty outside [0, 1]; the caller guarantees vbus_V > 0.
#pragma once

#include "focrt/control/scalar.hpp"
#include "focrt/foc/constants.hpp"
#include "focrt/foc/transforms.hpp"
#include "focrt/fw/hal.hpp"

namespace focrt::fw {

// RT.
template <typename T>
[[nodiscard]] inline PhaseDuties<T> isr_modulate(const foc::AlphaBeta<T>& v, T inv_vbus) {
  const T half_alpha = T(0.5) * v.alpha;
  const T beta_term = foc::kSqrt3Over2<T> * v.beta;
  T a = v.alpha;
  T b = -half_alpha + beta_term;
  T c = -half_alpha - beta_term;
  const T hi = control::max_of(a, control::max_of(b, c));
  const T lo = control::min_of(a, control::min_of(b, c));
  T scale = inv_vbus;
  const T span = (hi - lo) * inv_vbus;  // line-line demand as a fraction of the bus; the hexagon is ≤ 1
  if (span > T(1)) scale = inv_vbus / span;
  const T mid = T(0.5) * (hi + lo);
  a = T(0.5) + (a - mid) * scale;
  b = T(0.5) + (b - mid) * scale;
  c = T(0.5) + (c - mid) * scale;
  return {control::clamp_to(a, T(0), T(1)), control::clamp_to(b, T(0), T(1)),
          control::clamp_to(c, T(0), T(1))};
}

}  // namespace focrt::fw
