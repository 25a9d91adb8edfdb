// Gain design for the current and speed PI loops from a target bandwidth, run off the hot path (at
// configuration time). It must never be called from the ISR and never returns gains for an invalid plant
// (non-positive L, R or bandwidth gives an empty optional).
//
// Current loop: plant I(s)/V(s) = 1/(R + sL). PI C(s) = kp + ki/s = kp (s + ki/kp)/s. Choosing ki/kp = R/L
// cancels the plant pole; the open loop is kp/(sL) and the closed loop 1/(1 + s L/kp), a first-order
// low-pass with -3 dB bandwidth kp/(2 pi L). kp = 2 pi f L therefore gives bandwidth f (ignoring the
// sample-and-PWM delay; see docs/seed-discrepancies.md).
#pragma once

#include <optional>

#include "focrt/foc/constants.hpp"

namespace focrt::foc {

template <typename T>
struct PiGains {
  T kp{};
  T ki{};
};

// kp = 2 pi f L [V/A], ki = 2 pi f R [V/(A s)], for u = kp e + ki integral(e).
template <typename T>
[[nodiscard]] inline std::optional<PiGains<T>> current_pi_gains_from_bandwidth(T inductance_H,
                                                                               T resistance_ohm,
                                                                               T bandwidth_Hz) {
  if (!(inductance_H > T(0)) || !(resistance_ohm > T(0)) || !(bandwidth_Hz > T(0))) return std::nullopt;
  const T wc = kTwoPi<T> * bandwidth_Hz;
  return PiGains<T>{wc * inductance_H, wc * resistance_ohm};
}

// The seed's first form, kp = L/(2 tau), ki = R/(2 tau), with tau = 1/(2 pi f). It is the same pole-zero
// cancellation with half the gain: closed-loop bandwidth f/2. Provided so tests can show the difference.
template <typename T>
[[nodiscard]] inline std::optional<PiGains<T>> current_pi_gains_seed_half_tau(T inductance_H,
                                                                              T resistance_ohm,
                                                                              T bandwidth_Hz) {
  if (!(inductance_H > T(0)) || !(resistance_ohm > T(0)) || !(bandwidth_Hz > T(0))) return std::nullopt;
  const T tau_s = T(1) / (kTwoPi<T> * bandwidth_Hz);
  return PiGains<T>{inductance_H / (T(2) * tau_s), resistance_ohm / (T(2) * tau_s)};
}

// Closed-loop -3 dB bandwidth of the pole-cancelled current loop, kp/(2 pi L), delay ignored.
template <typename T>
[[nodiscard]] inline T current_loop_bandwidth_Hz(T kp, T inductance_H) {
  return kp / (kTwoPi<T> * inductance_H);
}

// Speed loop on the rigid-body plant omega_m(s)/iq(s) = Kt/(J s) (friction neglected). The PI output is
// iq [A], error in rad/s (mechanical). kp = 2 pi f J / Kt makes the proportional loop's crossover f; the
// integral zero is placed a factor zero_ratio below (ki = kp * 2 pi f / zero_ratio), so its phase cost at
// crossover is atan(1/zero_ratio) (about 14 degrees for 4).
template <typename T>
[[nodiscard]] inline std::optional<PiGains<T>> speed_pi_gains_from_bandwidth(T inertia_kgm2,
                                                                             T torque_constant_Nm_A,
                                                                             T bandwidth_Hz,
                                                                             T zero_ratio = T(4)) {
  if (!(inertia_kgm2 > T(0)) || !(torque_constant_Nm_A > T(0)) || !(bandwidth_Hz > T(0)) ||
      !(zero_ratio > T(0))) {
    return std::nullopt;
  }
  const T wc = kTwoPi<T> * bandwidth_Hz;
  const T kp = wc * inertia_kgm2 / torque_constant_Nm_A;
  return PiGains<T>{kp, kp * wc / zero_ratio};
}

}  // namespace focrt::foc
