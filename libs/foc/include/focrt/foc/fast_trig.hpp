// Fast sine/cosine and atan2 for the MCU: no tables, no libm calls, no division in sin/cos. Stated
// bounds (verified by tests/unit/foc over dense sweeps against the libm result in double):
//   fast_sin_cos: |error| <= 1e-6 for |theta| <= 1000 rad in float and 1e5 rad in double
//                 (range reduction by a two-part pi/2; the polynomials alone are good to ~3e-7).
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

// RT: sin and cos of theta together.
template <typename T>
[[nodiscard]] inline SinCos<T> fast_sin_cos(T theta_rad) {
  // pi/2 = kHi + kLo with kHi exact in 11 bits, so n * kHi is exact for |n| < 2^13 in float.
  constexpr T kTwoOverPi = T(2) / kPi<T>;
  constexpr T kHi = T(1.5703125);
  // The remainder is formed in double: pi/2 rounded to float is off by ~4e-8, which n would multiply.
  constexpr T kLo = static_cast<T>(std::numbers::pi / 2.0 - 1.5703125);
  const T scaled = theta_rad * kTwoOverPi;
  const std::int32_t n = static_cast<std::int32_t>(scaled >= T(0) ? scaled + T(0.5) : scaled - T(0.5));
  const T nf = static_cast<T>(n);
  const T r = (theta_rad - nf * kHi) - nf * kLo;  // |r| <= pi/4 (+ rounding)
  const T r2 = r * r;
  // Taylor to r^7 / r^8 on [-pi/4, pi/4]: truncation <= 3.2e-7 (sin), 2.5e-8 (cos).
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
