// Gain design for the current and speed PI loops from a target bandwidth, run off the hot path (at
// configuration time). It must never be called from the ISR and never returns gains for an invalid plant
// (non-positive L, R or bandwidth gives an empty optional).
//
// Current loop: plant I(s)/V(s) = 1/(R + sL). PI C(s) = kp + ki/s = kp (s + ki/kp)/s. Choosing ki/kp = R/L
// cancels the plant pole; the open loop is kp/(sL) and the closed loop 1/(1 + s L/kp), a first-order
// low-pass with -3 dB bandwidth kp/(2 pi L). kp = 2 pi f L therefore gives bandwidth f (ignoring the
// sample-and-PWM delay; see docs/seed-discrepancies.md).
#pragma once

#include <cmath>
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

// Closed-loop gain |I/I_ref| at frequency f of the SAMPLED current loop as the ISR runs it: plant
// 1/(R + sL) driven through a zero-order hold (per-period average voltage) at period ts, i[n+1] =
// a i[n] + b v[n] with a = exp(-R ts/L), b = (1 - a)/R; delay_periods whole periods between sampling the
// current and applying the voltage it produced (0: applied at once; 1: latched at the next PWM update,
// the usual ISR); PI as focrt::foc::Pi computes it (backward Euler: C(z) = kp + ki ts z/(z - 1)).
// Not RT (complex arithmetic, exp, cos, sin).
template <typename T>
[[nodiscard]] inline T sampled_current_loop_gain(T kp, T ki, T inductance_H, T resistance_ohm, T ts_s,
                                                 int delay_periods, T frequency_Hz) {
  struct C {
    T re, im;
  };
  auto mul = [](C x, C y) { return C{x.re * y.re - x.im * y.im, x.re * y.im + x.im * y.re}; };
  auto div = [](C x, C y) {
    const T d = y.re * y.re + y.im * y.im;
    return C{(x.re * y.re + x.im * y.im) / d, (x.im * y.re - x.re * y.im) / d};
  };
  const T a = std::exp(-resistance_ohm * ts_s / inductance_H);
  const T b = (T(1) - a) / resistance_ohm;
  const T w = kTwoPi<T> * frequency_Hz * ts_s;
  const C z{std::cos(w), std::sin(w)};
  const C plant = div(C{b, T(0)}, C{z.re - a, z.im});
  const C integ = div(C{ki * ts_s * z.re, ki * ts_s * z.im}, C{z.re - T(1), z.im});
  C open = mul(C{kp + integ.re, integ.im}, plant);
  const C z_inv{z.re, -z.im};
  for (int k = 0; k < delay_periods; ++k) open = mul(open, z_inv);
  const C closed = div(open, C{T(1) + open.re, open.im});
  return std::sqrt(closed.re * closed.re + closed.im * closed.im);
}

// Gains that put the -3 dB point of the SAMPLED loop (sampled_current_loop_gain) exactly at f: the zero
// still cancels the plant pole (ki/kp = R/L) and kp = g * 2 pi f L with g found by bisection. At 40 kHz
// and f = 2 kHz, g is about 0.83 with no delay and about 0.62 with one period of delay (the
// continuous-time design kp = 2 pi f L would give a -3 dB bandwidth of about 1.26 f and 2.4 f). Empty
// if the plant or rate is invalid or no stable gain reaches f. Not RT.
template <typename T>
[[nodiscard]] inline std::optional<PiGains<T>> current_pi_gains_for_sampled_bandwidth(T inductance_H,
                                                                                      T resistance_ohm,
                                                                                      T bandwidth_Hz, T ts_s,
                                                                                      int delay_periods) {
  const auto nominal = current_pi_gains_from_bandwidth(inductance_H, resistance_ohm, bandwidth_Hz);
  if (!nominal || !(ts_s > T(0)) || delay_periods < 0 || !(bandwidth_Hz < T(0.25) / ts_s))
    return std::nullopt;
  const T target = T(1) / std::sqrt(T(2));
  auto gain_at = [&](T g) {
    return sampled_current_loop_gain(g * nominal->kp, g * nominal->ki, inductance_H, resistance_ohm, ts_s,
                                     delay_periods, bandwidth_Hz);
  };
  // |T(f)| rises with g from 0; search where it crosses 1/sqrt(2), below the gain where it peaks.
  T lo = T(0);
  T hi = T(0.05);
  while (gain_at(hi) < target) {
    lo = hi;
    hi *= T(1.25);
    if (hi > T(4)) return std::nullopt;
  }
  for (int it = 0; it < 60; ++it) {
    const T mid = T(0.5) * (lo + hi);
    (gain_at(mid) < target ? lo : hi) = mid;
  }
  const T g = T(0.5) * (lo + hi);
  return PiGains<T>{g * nominal->kp, g * nominal->ki};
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

// Seed section 9 rules of thumb: the current-loop bandwidth is typically a tenth of the switching
// frequency, and the electrical time constant of one axis is L/R (the plant pole the PI zero cancels).
template <typename T>
[[nodiscard]] inline T current_bandwidth_rule_of_thumb_Hz(T switching_frequency_Hz) {
  return switching_frequency_Hz / T(10);
}

template <typename T>
[[nodiscard]] inline T electrical_time_constant_s(T inductance_H, T resistance_ohm) {
  return resistance_ohm > T(0) ? inductance_H / resistance_ohm : T(0);
}

// Speed-loop time constant of a proportional speed loop on the rigid body J dw/dt = Kt iq:
// tau = J / (Kt kp). The seed writes J / Kp, which holds only when the loop outputs torque (Kt = 1);
// see docs/seed-discrepancies.md section 9.
template <typename T>
[[nodiscard]] inline T speed_loop_time_constant_s(T inertia_kgm2, T kp_A_per_rad_s, T torque_constant_Nm_A) {
  const T gain = kp_A_per_rad_s * torque_constant_Nm_A;
  return gain > T(0) ? inertia_kgm2 / gain : T(0);
}

}  // namespace focrt::foc
