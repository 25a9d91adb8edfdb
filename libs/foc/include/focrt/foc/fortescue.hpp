// Fortescue symmetrical components of a three-phase phasor set: zero, positive and negative sequence,
// with the seed's 1/3-scaled matrix and a = e^(j 2 pi / 3), and the inverse. Includes the minimal phasor
// arithmetic it needs (no <complex>, which the freestanding list excludes). Off the hot path in practice
// (diagnostics of imbalance); it must never be used on instantaneous samples as if they were phasors.
#pragma once

#include <cmath>

#include "focrt/foc/constants.hpp"

namespace focrt::foc {

template <typename T>
struct Phasor {
  T re{};
  T im{};

  friend constexpr Phasor operator+(Phasor x, Phasor y) { return {x.re + y.re, x.im + y.im}; }
  friend constexpr Phasor operator-(Phasor x, Phasor y) { return {x.re - y.re, x.im - y.im}; }
  friend constexpr Phasor operator*(Phasor x, Phasor y) {
    return {x.re * y.re - x.im * y.im, x.re * y.im + x.im * y.re};
  }
  friend constexpr Phasor operator*(T s, Phasor x) { return {s * x.re, s * x.im}; }
};

template <typename T>
[[nodiscard]] inline Phasor<T> phasor_from_polar(T magnitude, T angle_rad) {
  return {magnitude * std::cos(angle_rad), magnitude * std::sin(angle_rad)};
}

template <typename T>
[[nodiscard]] inline T magnitude(const Phasor<T>& x) {
  return std::sqrt(x.re * x.re + x.im * x.im);
}

// a = e^(j 120 deg) and a^2 = e^(-j 120 deg).
template <typename T>
inline constexpr Phasor<T> kFortescueA{T(-0.5), kSqrt3Over2<T>};
template <typename T>
inline constexpr Phasor<T> kFortescueA2{T(-0.5), -kSqrt3Over2<T>};

template <typename T>
struct SequenceComponents {
  Phasor<T> zero{};
  Phasor<T> positive{};  // reference phase a; b lags a by 120 degrees (a -> b -> c)
  Phasor<T> negative{};  // reference phase a; b leads a by 120 degrees
};

template <typename T>
struct PhasePhasors {
  Phasor<T> a{};
  Phasor<T> b{};
  Phasor<T> c{};
};

// [0 + -] = (1/3) [[1 1 1] [1 a a^2] [1 a^2 a]] [a b c].
template <typename T>
[[nodiscard]] inline SequenceComponents<T> fortescue(const Phasor<T>& a, const Phasor<T>& b,
                                                     const Phasor<T>& c) {
  const T third = kOneThird<T>;
  return {third * (a + b + c), third * (a + kFortescueA<T> * b + kFortescueA2<T> * c),
          third * (a + kFortescueA2<T> * b + kFortescueA<T> * c)};
}

template <typename T>
[[nodiscard]] inline SequenceComponents<T> fortescue(const PhasePhasors<T>& x) {
  return fortescue(x.a, x.b, x.c);
}

// [a b c] = [[1 1 1] [1 a^2 a] [1 a a^2]] [0 + -].
template <typename T>
[[nodiscard]] inline PhasePhasors<T> inverse_fortescue(const SequenceComponents<T>& s) {
  return {s.zero + s.positive + s.negative,
          s.zero + kFortescueA2<T> * s.positive + kFortescueA<T> * s.negative,
          s.zero + kFortescueA<T> * s.positive + kFortescueA2<T> * s.negative};
}

}  // namespace focrt::foc
