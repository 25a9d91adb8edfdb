// Branch-free-friendly scalar helpers for the ISR. std::fmin/fmax/floor are library calls on a Cortex-M4F
// (FPv4 has no VMINNM/VRINTM), costing tens of instructions each; these compile to a compare and a
// conditional move or a VCVT. They differ from the std versions only for NaN (propagated, not dropped):
// callers that can see NaN test for it themselves. Valid for |x| < 2^31.
#pragma once

#include <cstdint>

namespace focrt::control {

template <typename T>
constexpr T min_of(T a, T b) {
  return b < a ? b : a;
}
template <typename T>
constexpr T max_of(T a, T b) {
  return a < b ? b : a;
}
template <typename T>
constexpr T clamp_to(T x, T lo, T hi) {
  return x < lo ? lo : (hi < x ? hi : x);
}
// floor(x) for |x| < 2^31.
template <typename T>
constexpr T floor_small(T x) {
  const T t = T(static_cast<std::int32_t>(x));  // truncates toward zero
  return t > x ? t - T(1) : t;
}
// x − round(x), in [−0.5, 0.5].
template <typename T>
constexpr T wrap_half_small(T x) {
  return x - floor_small(x + T(0.5));
}

// Compensated (Kahan) running sum: position setpoints integrate increments of v·dt that are far below the
// float spacing at large positions (at 300 rev a float step is 3e-5 rev, at 0.02 rev/s and 40 kHz the
// increment is 5e-7); plain += would stall there. Must not be compiled with -ffast-math (reassociation).
template <typename T>
struct CompensatedSum {
  T sum = T(0);
  T carry = T(0);
  void set(T x) {
    sum = x;
    carry = T(0);
  }
  void add(T x) {
    const T y = x - carry;
    const T t = sum + y;
    carry = (t - sum) - y;
    sum = t;
  }
};

}  // namespace focrt::control
