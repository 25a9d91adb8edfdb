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
  const T a = v.alpha;
  const T b = -half_alpha + beta_term;
  const T c = -half_alpha - beta_term;
  const T hi = control::max_of(a, control::max_of(b, c));
  const T lo = control::min_of(a, control::min_of(b, c));
  // |x − mid| ≤ (hi − lo)/2, so with the span scaled to ≤ 1 every duty lies in [0, 1]; the factor just
  // below 1 keeps the last-ulp rounding inside too, so no per-phase clamp is needed.
  T scale = inv_vbus * T(0.9999995);
  const T span = (hi - lo) * inv_vbus;  // line-line demand as a fraction of the bus; the hexagon is ≤ 1
  if (span > T(1)) scale = scale / span;
  const T mid = T(0.5) * (hi + lo);
  return {T(0.5) + (a - mid) * scale, T(0.5) + (b - mid) * scale, T(0.5) + (c - mid) * scale};
}

}  // namespace focrt::fw
