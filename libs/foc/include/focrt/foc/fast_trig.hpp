// Fast sine/cosine and atan2 for the MCU: no tables, no libm calls, no division in sin/cos. Stated
// bounds (verified by tests/unit/foc over dense sweeps against the libm result in double):
//   fast_sin_cos: |error| <= 1e-6 for |theta| <= 1000 rad in float and 1e5 rad in double
//                 (range reduction by a two-part pi/2; the polynomials alone are good to ~3e-7);
//   fast_sin_cos_turns: the same for an angle in turns, |error| <= 1e-6 for |turns| <= 1e4 in float.
//   fast_atan2:   |error| <= 2e-5 rad, result in (-pi, pi], fast_atan2(0, 0) = 0.
// These are for control, not for accumulating angles: the caller keeps angles wrapped.
#pragma once

#include <cstdint>
#include <numbers>

#include "focrt/foc/constants.hpp"

namespace focrt::foc {

template <typename T>
struct SinCos {
  T sin{};
  T cos{};
};

namespace detail {
// sin and cos of n*pi/2 + r for |r| <= pi/4 (+ rounding): Taylor to r^7 / r^8, truncation <= 3.2e-7 (sin),
// 2.5e-8 (cos), then the quadrant n mod 4.
template <typename T>
[[nodiscard]] inline SinCos<T> sin_cos_quadrant(std::int32_t n, T r) {
  const T r2 = r * r;
  const T s = r * (T(1) + r2 * (T(-1.0 / 6.0) + r2 * (T(1.0 / 120.0) + r2 * T(-1.0 / 5040.0))));
  const T c = T(1) + r2 * (T(-0.5) + r2 * (T(1.0 / 24.0) + r2 * (T(-1.0 / 720.0) + r2 * T(1.0 / 40320.0))));
  switch (static_cast<std::uint32_t>(n) & 3U) {
    case 0U:
      return {s, c};
    case 1U:
      return {c, -s};
    case 2U:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

template <typename T>
[[nodiscard]] inline std::int32_t round_to_int(T x) {
  return static_cast<std::int32_t>(x >= T(0) ? x + T(0.5) : x - T(0.5));
}
}  // namespace detail

// RT: sin and cos of theta together.
template <typename T>
[[nodiscard]] inline SinCos<T> fast_sin_cos(T theta_rad) {
  // pi/2 = kHi + kLo with kHi exact in 11 bits, so n * kHi is exact for |n| < 2^13 in float.
  constexpr T kTwoOverPi = T(2) / kPi<T>;
  constexpr T kHi = T(1.5703125);
  // The remainder is formed in double: pi/2 rounded to float is off by ~4e-8, which n would multiply.
  constexpr T kLo = static_cast<T>(std::numbers::pi / 2.0 - 1.5703125);
  const std::int32_t n = detail::round_to_int(theta_rad * kTwoOverPi);
  const T nf = static_cast<T>(n);
  return detail::sin_cos_quadrant(n, (theta_rad - nf * kHi) - nf * kLo);  // |r| <= pi/4 (+ rounding)
}

// RT: sin and cos of the angle 2*pi*turns. The reduction to a quarter turn is exact in turns (4*turns
// minus its nearest integer), so no two-part pi/2 is needed and the error is the polynomials' own
// (<= 1e-6 for |turns| <= 1e4 in float): the form for an angle that comes in turns, as an encoder's does.
template <typename T>
[[nodiscard]] inline SinCos<T> fast_sin_cos_turns(T turns) {
  const T q = turns * T(4);
  const std::int32_t n = detail::round_to_int(q);
  return detail::sin_cos_quadrant(n, (q - static_cast<T>(n)) * kHalfPi<T>);
}

// RT: atan2(y, x). Octant reduction to |z| <= 1, then the Abramowitz & Stegun 4.4.49 polynomial
// (|error| <= 1e-5 on [-1, 1]).
template <typename T>
[[nodiscard]] inline T fast_atan2(T y, T x) {
  const T ax = x < T(0) ? -x : x;
  const T ay = y < T(0) ? -y : y;
  if (ax == T(0) && ay == T(0)) return T(0);
  const bool swap = ay > ax;
  const T z = swap ? ax / ay : ay / ax;  // in [0, 1]
  const T z2 = z * z;
  T a = z * (T(0.9998660) +
             z2 * (T(-0.3302995) + z2 * (T(0.1801410) + z2 * (T(-0.0851330) + z2 * T(0.0208351)))));
  if (swap) a = kHalfPi<T> - a;
  if (x < T(0)) a = kPi<T> - a;
  return y < T(0) ? -a : a;
}

}  // namespace focrt::foc
