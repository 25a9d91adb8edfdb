// Clarke and Park transforms in the one convention of docs/conventions.md: amplitude-invariant Clarke,
// Park with theta = electrical angle of the rotor d axis from phase a, q leading d by 90 degrees.
// Pure, allocation-free, ISR-safe. This unit must never choose another scaling (power-invariant) or sign:
// every other unit and the plant rely on dq values being peak phase amplitudes.
#pragma once

#include <cmath>

#include "focrt/foc/constants.hpp"

namespace focrt::foc {

template <typename T>
struct Abc {
  T a{};
  T b{};
  T c{};
};

template <typename T>
struct AlphaBeta {
  T alpha{};
  T beta{};
};

template <typename T>
struct AlphaBetaZero {
  T alpha{};
  T beta{};
  T zero{};
};

template <typename T>
struct Dq {
  T d{};
  T q{};
};

// RT: two measured phases, the third implied by a + b + c = 0 (the seed's form).
template <typename T>
[[nodiscard]] inline AlphaBeta<T> clarke(T a, T b) {
  return {a, (a + T(2) * b) * kInvSqrt3<T>};
}

// RT: three phases; the zero-sequence part is separated out instead of being folded into alpha.
template <typename T>
[[nodiscard]] inline AlphaBetaZero<T> clarke(const Abc<T>& x) {
  return {kTwoThirds<T> * (x.a - T(0.5) * (x.b + x.c)), (x.b - x.c) * kInvSqrt3<T>,
          (x.a + x.b + x.c) * kOneThird<T>};
}

// RT: inverse of clarke(Abc); the zero-sequence part is added to every phase.
template <typename T>
[[nodiscard]] inline Abc<T> inverse_clarke(const AlphaBeta<T>& v, T zero = T(0)) {
  const T half_alpha = T(0.5) * v.alpha;
  const T beta_term = kSqrt3Over2<T> * v.beta;
  return {v.alpha + zero, -half_alpha + beta_term + zero, -half_alpha - beta_term + zero};
}

template <typename T>
[[nodiscard]] inline Abc<T> inverse_clarke(const AlphaBetaZero<T>& v) {
  return inverse_clarke(AlphaBeta<T>{v.alpha, v.beta}, v.zero);
}

// RT: rotate the stationary vector into the rotor frame. sin/cos are passed in so one evaluation serves
// Park and inverse Park in the same ISR step.
template <typename T>
[[nodiscard]] inline Dq<T> park(const AlphaBeta<T>& v, T sin_theta, T cos_theta) {
  return {v.alpha * cos_theta + v.beta * sin_theta, -v.alpha * sin_theta + v.beta * cos_theta};
}

template <typename T>
[[nodiscard]] inline Dq<T> park(const AlphaBeta<T>& v, T theta_rad) {
  return park(v, std::sin(theta_rad), std::cos(theta_rad));
}

template <typename T>
[[nodiscard]] inline AlphaBeta<T> inverse_park(const Dq<T>& v, T sin_theta, T cos_theta) {
  return {v.d * cos_theta - v.q * sin_theta, v.d * sin_theta + v.q * cos_theta};
}

template <typename T>
[[nodiscard]] inline AlphaBeta<T> inverse_park(const Dq<T>& v, T theta_rad) {
  return inverse_park(v, std::sin(theta_rad), std::cos(theta_rad));
}

template <typename T>
[[nodiscard]] inline T magnitude(const AlphaBeta<T>& v) {
  return std::sqrt(v.alpha * v.alpha + v.beta * v.beta);
}

template <typename T>
[[nodiscard]] inline T magnitude(const Dq<T>& v) {
  return std::sqrt(v.d * v.d + v.q * v.q);
}

}  // namespace focrt::foc
