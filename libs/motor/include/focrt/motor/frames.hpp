// Three-phase, stationary (alpha-beta) and rotor (dq) quantities and the transforms between them, for the
// plant's own use. The plant deliberately does not use libs/foc: tests of the FOC code against the plant
// must compare two independent computations. Conventions are those of docs/conventions.md
// (amplitude-invariant Clarke, Park with d on the magnet's north pole). Never depends on any other focrt lib.
#pragma once

#include <cmath>
#include <numbers>

namespace focrt::motor {

template <typename T = double>
struct Abc {
  T a{};
  T b{};
  T c{};
};

template <typename T = double>
struct AlphaBeta {
  T alpha{};
  T beta{};
};

template <typename T = double>
struct Dq {
  T d{};
  T q{};
};

namespace frames {

template <typename T>
inline constexpr T kTwoPiOver3 = T(2) * std::numbers::pi_v<T> / T(3);

// Amplitude-invariant Clarke of a three-phase set; the zero-sequence part (a + b + c)/3 drops out, which is
// exactly what a floating star point does to it.
template <typename T>
AlphaBeta<T> to_alpha_beta(const Abc<T>& x) {
  return {T(2) / T(3) * (x.a - T(0.5) * x.b - T(0.5) * x.c), (x.b - x.c) / std::numbers::sqrt3_v<T>};
}

template <typename T>
Abc<T> to_abc(const AlphaBeta<T>& x) {
  const T h = T(0.5) * std::numbers::sqrt3_v<T> * x.beta;
  return {x.alpha, T(-0.5) * x.alpha + h, T(-0.5) * x.alpha - h};
}

template <typename T>
Dq<T> to_dq(const AlphaBeta<T>& x, T theta_rad) {
  const T c = std::cos(theta_rad);
  const T s = std::sin(theta_rad);
  return {x.alpha * c + x.beta * s, -x.alpha * s + x.beta * c};
}

template <typename T>
AlphaBeta<T> to_alpha_beta(const Dq<T>& x, T theta_rad) {
  const T c = std::cos(theta_rad);
  const T s = std::sin(theta_rad);
  return {x.d * c - x.q * s, x.d * s + x.q * c};
}

template <typename T>
T at(const Abc<T>& x, int phase) {
  return phase == 0 ? x.a : (phase == 1 ? x.b : x.c);
}

template <typename T>
T& at(Abc<T>& x, int phase) {
  return phase == 0 ? x.a : (phase == 1 ? x.b : x.c);
}

// Wraps an angle into [0, 2*pi).
template <typename T>
T wrap_two_pi(T angle_rad) {
  const T two_pi = T(2) * std::numbers::pi_v<T>;
  T w = std::fmod(angle_rad, two_pi);
  if (w < T(0)) w += two_pi;
  if (w >= two_pi) w -= two_pi;
  return w;
}

}  // namespace frames
}  // namespace focrt::motor
