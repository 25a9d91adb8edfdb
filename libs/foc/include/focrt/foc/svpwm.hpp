// Space-vector PWM: turns a stationary-frame voltage command into three leg duties in [0, 1], by the
// seed's sector / T1 / T2 / T0 construction and, equivalently, by min/max zero-sequence injection; plus
// sinusoidal PWM and six-step commutation for comparison. Pure and ISR-safe. It must never return a duty
// outside [0, 1] or an unflagged distorted output: anything past the linear limit is clamped by the
// chosen policy and reported as saturated.
//
// Geometry (amplitude-invariant Clarke, docs/conventions.md): active vector V_k has switching pattern
// V1=100, V2=110, V3=010, V4=011, V5=001, V6=101 (bits a b c) and points at (k-1)*60 degrees with
// magnitude (2/3)*Vbus. Sector k spans [(k-1)*60, k*60) degrees. The hexagon's inscribed circle has radius
// Vbus/sqrt(3); it touches the hexagon at mid-sector (30 degrees into each sector), not at the sector edges.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "focrt/foc/constants.hpp"
#include "focrt/foc/transforms.hpp"

namespace focrt::foc {

enum class Overmodulation {
  kClampCircle,   // scale |v| down to Vbus/sqrt(3): sinusoidal phase voltages, less than the full hexagon
  kClampHexagon,  // project radially onto the hexagon boundary: preserves angle, uses the whole hexagon
};

template <typename T>
struct SvpwmResult {
  Abc<T> duty{T(0.5), T(0.5), T(0.5)};
  int sector = 1;  // 1..6
  T t1{};          // on-time of V_sector, fraction of Ts
  T t2{};          // on-time of V_(sector+1), fraction of Ts
  T t0{T(1)};      // both zero vectors together, fraction of Ts (T0/2 at each end of the period)
  bool saturated = false;
};

template <typename T>
struct SpwmResult {
  Abc<T> duty{T(0.5), T(0.5), T(0.5)};
  bool saturated = false;
};

namespace detail {

// Switching patterns {a, b, c} of V1..V6 (index 0..5).
inline constexpr std::array<std::array<int, 3>, 6> kActiveVectorBits{
    {{1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, {1, 0, 1}}};

// cos and sin of (k-1)*60 degrees, k = 1..6 (index 0..5), exact to T.
template <typename T>
inline constexpr std::array<T, 6> kSectorCos{T(1), T(0.5), T(-0.5), T(-1), T(-0.5), T(0.5)};
template <typename T>
inline constexpr std::array<T, 6> kSectorSin{T(0), kSqrt3Over2<T>,  kSqrt3Over2<T>,
                                             T(0), -kSqrt3Over2<T>, -kSqrt3Over2<T>};

}  // namespace detail

// RT: sector 1..6 of a stationary-frame vector, by comparisons only (no atan2). Sector k is the half-open
// wedge [(k-1)*60, k*60) degrees; the zero vector is sector 1.
template <typename T>
[[nodiscard]] inline int svpwm_sector(const AlphaBeta<T>& v) {
  const T s3a = kSqrt3<T> * v.alpha;
  if (v.beta >= T(0) && v.beta < s3a) return 1;     // [0, 60)
  if (v.beta >= s3a && v.beta > -s3a) return 2;     // [60, 120)
  if (v.beta > T(0)) return 3;                      // [120, 180)
  if (v.beta == T(0) && v.alpha == T(0)) return 1;  // zero vector
  if (v.beta > s3a) return 4;                       // [180, 240)
  if (v.beta < -s3a) return 5;                      // [240, 300)
  return 6;                                         // [300, 360)
}

// RT: the linear-region limit |v| <= Vbus/sqrt(3) (inscribed circle).
template <typename T>
[[nodiscard]] inline T svpwm_linear_limit_V(T vbus_V) {
  return vbus_V * kInvSqrt3<T>;
}

namespace detail {

template <typename T>
[[nodiscard]] inline bool clamp_circle(AlphaBeta<T>& v, T limit_V) {
  const T mag2 = v.alpha * v.alpha + v.beta * v.beta;
  if (mag2 <= limit_V * limit_V) return false;
  const T scale = limit_V / std::sqrt(mag2);
  v.alpha *= scale;
  v.beta *= scale;
  return true;
}

template <typename T>
[[nodiscard]] inline bool valid_bus(T vbus_V) {
  return vbus_V > T(0) && std::isfinite(vbus_V);
}

// Duties are clamped once more only to absorb last-ulp rounding at the hexagon edge.
template <typename T>
[[nodiscard]] inline T clamp_duty(T d) {
  return std::clamp(d, T(0), T(1));
}

}  // namespace detail

// RT: the seed's method. Rotate v back into sector 1 (theta_s = angle within the sector), then
//   T1 = sqrt(3) * |v|/Vbus * sin(60deg - theta_s),  T2 = sqrt(3) * |v|/Vbus * sin(theta_s),  T0 = 1 - T1 -
//   T2
// (fractions of Ts), evaluated without trig from the rotated components x = |v|cos(theta_s), y =
// |v|sin(theta_s). Zero vectors are split T0/2 at each end (centre-aligned), so leg x is on for
//   duty_x = T0/2 + T1*bit_x(V_k) + T2*bit_x(V_k+1).
template <typename T>
[[nodiscard]] inline SvpwmResult<T> svpwm_sector_times(
    AlphaBeta<T> v, T vbus_V, Overmodulation policy = Overmodulation::kClampHexagon) {
  SvpwmResult<T> out;
  if (!detail::valid_bus(vbus_V)) {
    out.saturated = true;
    return out;
  }
  if (policy == Overmodulation::kClampCircle) {
    out.saturated = detail::clamp_circle(v, svpwm_linear_limit_V(vbus_V));
  }
  const int sector = svpwm_sector(v);
  const int k = sector - 1;
  const T c = detail::kSectorCos<T>[static_cast<std::size_t>(k)];
  const T s = detail::kSectorSin<T>[static_cast<std::size_t>(k)];
  const T x = v.alpha * c + v.beta * s;
  const T y = -v.alpha * s + v.beta * c;
  const T inv_vbus = T(1) / vbus_V;
  // sqrt(3)*(sin60*x - cos60*y) = 1.5x - (sqrt3/2)y ; sqrt(3)*y.
  T t1 = (T(1.5) * x - kSqrt3Over2<T> * y) * inv_vbus;
  T t2 = kSqrt3<T> * y * inv_vbus;
  t1 = std::max(t1, T(0));
  t2 = std::max(t2, T(0));
  const T active = t1 + t2;
  if (active > T(1)) {
    // Outside the hexagon: radial projection keeps the angle (t1:t2 ratio) and fills the period.
    const T scale = T(1) / active;
    t1 *= scale;
    t2 *= scale;
    out.saturated = true;
  }
  const T t0 = std::max(T(1) - t1 - t2, T(0));
  const auto& first = detail::kActiveVectorBits[static_cast<std::size_t>(k)];
  const auto& second = detail::kActiveVectorBits[static_cast<std::size_t>((k + 1) % 6)];
  const T half_t0 = T(0.5) * t0;
  auto leg = [&](std::size_t i) {
    return detail::clamp_duty(half_t0 + (first[i] != 0 ? t1 : T(0)) + (second[i] != 0 ? t2 : T(0)));
  };
  out.duty = {leg(0), leg(1), leg(2)};
  out.sector = sector;
  out.t1 = t1;
  out.t2 = t2;
  out.t0 = t0;
  return out;
}

// RT: the same modulation by min/max zero-sequence injection (moteus / ODrive style): inverse Clarke,
// subtract the mid-point of the largest and smallest phase voltage, duty_x = 0.5 + v_x/Vbus. T1/T2/T0 are
// recovered from the sorted duties so both methods return comparable results.
template <typename T>
[[nodiscard]] inline SvpwmResult<T> svpwm_min_max(AlphaBeta<T> v, T vbus_V,
                                                  Overmodulation policy = Overmodulation::kClampHexagon) {
  SvpwmResult<T> out;
  if (!detail::valid_bus(vbus_V)) {
    out.saturated = true;
    return out;
  }
  if (policy == Overmodulation::kClampCircle) {
    out.saturated = detail::clamp_circle(v, svpwm_linear_limit_V(vbus_V));
  }
  Abc<T> p = inverse_clarke(v);
  T vmax = std::max({p.a, p.b, p.c});
  T vmin = std::min({p.a, p.b, p.c});
  const T span = vmax - vmin;  // line-line peak demand; the hexagon is span <= Vbus
  if (span > vbus_V) {
    const T scale = vbus_V / span;
    p = {p.a * scale, p.b * scale, p.c * scale};
    vmax *= scale;
    vmin *= scale;
    v.alpha *= scale;
    v.beta *= scale;
    out.saturated = true;
  }
  const T offset = T(0.5) * (vmax + vmin);
  const T inv_vbus = T(1) / vbus_V;
  out.duty = {detail::clamp_duty(T(0.5) + (p.a - offset) * inv_vbus),
              detail::clamp_duty(T(0.5) + (p.b - offset) * inv_vbus),
              detail::clamp_duty(T(0.5) + (p.c - offset) * inv_vbus)};
  out.sector = svpwm_sector(v);
  const T dmax = std::max({out.duty.a, out.duty.b, out.duty.c});
  const T dmin = std::min({out.duty.a, out.duty.b, out.duty.c});
  const T dmid = out.duty.a + out.duty.b + out.duty.c - dmax - dmin;
  // Odd sectors start on a one-bit vector (V1, V3, V5): the middle leg is on only during T2.
  if (out.sector % 2 == 1) {
    out.t2 = dmid - dmin;
    out.t1 = dmax - dmid;
  } else {
    out.t1 = dmid - dmin;
    out.t2 = dmax - dmid;
  }
  out.t0 = T(1) - (dmax - dmin);
  return out;
}

// The duties alone, for the ISR: what svpwm_duties() returns.
template <typename T>
struct SvpwmDuties {
  Abc<T> duty{T(0.5), T(0.5), T(0.5)};
  bool saturated = false;  // the vector lay outside the hexagon and was scaled onto it
};

// RT: the same min/max modulation reduced to the three duties (no sector, no on-times): for every vector
// inside the hexagon the duties equal svpwm_min_max()'s; a vector outside it is scaled radially onto it,
// as kClampHexagon does. An invalid bus (not > 0, NaN) gives 0.5 on every leg and is flagged; an infinite
// one gives 0.5 unflagged (no voltage can be produced). For a finite v the duties never leave [0, 1]: |x -
// mid| <= (hi - lo)/2, so with the span scaled to <= 1 every duty lies in [0, 1], and the factor just below 1
// keeps the last-ulp rounding inside too, so no per-phase clamp is needed.
template <typename T>
[[nodiscard]] inline SvpwmDuties<T> svpwm_duties(const AlphaBeta<T>& v, T vbus_V) {
  SvpwmDuties<T> out;
  const T half_alpha = T(0.5) * v.alpha;
  const T beta_term = kSqrt3Over2<T> * v.beta;
  const T a = v.alpha;
  const T b = -half_alpha + beta_term;
  const T c = -half_alpha - beta_term;
  const T hi = a < b ? (b < c ? c : b) : (a < c ? c : a);
  const T lo = b < a ? (c < b ? c : b) : (c < a ? c : a);
  const bool bus_ok = vbus_V > T(0);
  const T inv_vbus = bus_ok ? T(1) / vbus_V : T(0);
  T scale = inv_vbus * T(0.9999995);
  const T span = (hi - lo) * inv_vbus;  // line-line demand as a fraction of the bus; the hexagon is <= 1
  out.saturated = !bus_ok;
  if (span > T(1)) {
    scale = scale / span;
    out.saturated = true;
  }
  const T mid = T(0.5) * (hi + lo);
  out.duty = {T(0.5) + (a - mid) * scale, T(0.5) + (b - mid) * scale, T(0.5) + (c - mid) * scale};
  return out;
}

// RT: sinusoidal PWM, no zero-sequence injection: duty_x = 0.5 + v_x/Vbus. Linear to |v| = Vbus/2;
// beyond that the magnitude is clamped to Vbus/2 and flagged.
template <typename T>
[[nodiscard]] inline SpwmResult<T> spwm(AlphaBeta<T> v, T vbus_V) {
  SpwmResult<T> out;
  if (!detail::valid_bus(vbus_V)) {
    out.saturated = true;
    return out;
  }
  out.saturated = detail::clamp_circle(v, T(0.5) * vbus_V);
  const Abc<T> p = inverse_clarke(v);
  const T inv_vbus = T(1) / vbus_V;
  out.duty = {detail::clamp_duty(T(0.5) + p.a * inv_vbus), detail::clamp_duty(T(0.5) + p.b * inv_vbus),
              detail::clamp_duty(T(0.5) + p.c * inv_vbus)};
  return out;
}

enum class SixStepMode {
  kConduction120,  // two legs switch, the third floats (trapezoidal BLDC drive)
  kConduction180,  // all three legs driven, square wave (one of the six active vectors at a time)
};

template <typename T>
struct SixStepResult {
  Abc<T> duty{T(0.5), T(0.5), T(0.5)};
  int step = 1;             // 1..6
  int floating_phase = -1;  // 0 = a, 1 = b, 2 = c; -1 when every leg is driven (180 degree mode)
};

// RT: six-step commutation from the electrical rotor angle. The applied vector is the one of the six that
// is nearest to the q axis (theta + 90 degrees), so it stays within +-30 degrees of q: the torque ripple
// FOC removes. amplitude_duty in [0, 1]: the driven-high leg gets 0.5 + amplitude/2, driven-low
// 0.5 - amplitude/2. 120-degree mode: the current path is phase-to-phase (current vector at 30 + 60k
// degrees); the floating leg is reported and given duty 0.5 as a placeholder: a caller that models the
// open leg (zero current) must honour floating_phase rather than drive 0.5. 180-degree mode: voltage vector
// V_k at (k-1)*60 degrees. Pass theta + advance for a commutation advance.
template <typename T>
[[nodiscard]] inline SixStepResult<T> six_step(T theta_rad, T amplitude_duty,
                                               SixStepMode mode = SixStepMode::kConduction120) {
  SixStepResult<T> out;
  const T amp = std::clamp(amplitude_duty, T(0), T(1));
  const T hi = T(0.5) + T(0.5) * amp;
  const T lo = T(0.5) - T(0.5) * amp;
  const T q_angle = theta_rad + kHalfPi<T>;
  if (mode == SixStepMode::kConduction180) {
    // Nearest V_k: k-1 = round(q_angle / 60deg) mod 6.
    const T turns = std::floor(q_angle / kPiOver3<T> + T(0.5));
    int k = static_cast<int>(turns - T(6) * std::floor(turns / T(6)));
    k = std::clamp(k, 0, 5);
    const auto& bits = detail::kActiveVectorBits[static_cast<std::size_t>(k)];
    out.duty = {bits[0] != 0 ? hi : lo, bits[1] != 0 ? hi : lo, bits[2] != 0 ? hi : lo};
    out.step = k + 1;
    out.floating_phase = -1;
    return out;
  }
  // Phase-to-phase current directions at 30 + 60j degrees, j = 0..5: {+phase, -phase, floating}.
  static constexpr std::array<std::array<int, 3>, 6> kPairs{{
      {0, 2, 1},  // 30:  a+ c-
      {1, 2, 0},  // 90:  b+ c-
      {1, 0, 2},  // 150: b+ a-
      {2, 0, 1},  // 210: c+ a-
      {2, 1, 0},  // 270: c+ b-
      {0, 1, 2},  // 330: a+ b-
  }};
  const T turns = std::floor((q_angle - kPi<T> / T(6)) / kPiOver3<T> + T(0.5));
  int j = static_cast<int>(turns - T(6) * std::floor(turns / T(6)));
  j = std::clamp(j, 0, 5);
  const auto& pair = kPairs[static_cast<std::size_t>(j)];
  std::array<T, 3> d{T(0.5), T(0.5), T(0.5)};
  d[static_cast<std::size_t>(pair[0])] = hi;
  d[static_cast<std::size_t>(pair[1])] = lo;
  out.duty = {d[0], d[1], d[2]};
  out.step = j + 1;
  out.floating_phase = pair[2];
  return out;
}

}  // namespace focrt::foc
