// Shared helpers for the libs/foc unit tests: the scalar types under test, tolerances per type, and
// independent reference computations written directly from docs/conventions.md (not from the code).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace focrt::foc::test {

using Scalars = ::testing::Types<float, double>;

// Declares `Name` as a typed test suite over Scalars: each TYPED_TEST(Name, ...) runs for float and double.
#define FOCRT_FOC_SCALAR_TEST_SUITE(Name) \
  template <typename T>                   \
  class Name : public ::testing::Test {}; \
  TYPED_TEST_SUITE(Name, ::focrt::foc::test::Scalars)

// Absolute tolerance for O(1) quantities after a handful of operations.
template <typename T>
constexpr T tol() {
  if constexpr (sizeof(T) == sizeof(float)) {
    return T(2e-5);
  } else {
    return T(1e-12);
  }
}

constexpr double kPiD = std::numbers::pi;

// A balanced positive-sequence set of peak x at angle theta (docs/conventions.md).
template <typename T>
struct BalancedSet {
  T a, b, c;
};
template <typename T>
BalancedSet<T> balanced(double x, double theta) {
  return {static_cast<T>(x * std::cos(theta)), static_cast<T>(x * std::cos(theta - 2.0 * kPiD / 3.0)),
          static_cast<T>(x * std::cos(theta + 2.0 * kPiD / 3.0))};
}

// Phase-to-star voltages from leg duties (docs/conventions.md inverter section), in double.
struct StarVoltages {
  double a, b, c, alpha, beta;
};
inline StarVoltages star_voltages(double da, double db, double dc, double vbus) {
  const double va0 = da * vbus, vb0 = db * vbus, vc0 = dc * vbus;
  const double vn = (va0 + vb0 + vc0) / 3.0;
  StarVoltages s{va0 - vn, vb0 - vn, vc0 - vn, 0.0, 0.0};
  // Amplitude-invariant Clarke written out from the definition.
  s.alpha = (2.0 / 3.0) * (s.a - 0.5 * s.b - 0.5 * s.c);
  s.beta = (s.b - s.c) / std::sqrt(3.0);
  return s;
}

}  // namespace focrt::foc::test
