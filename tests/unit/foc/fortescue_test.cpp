#include "focrt/foc/fortescue.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(FortescueTest);

// Rotation written independently of the library's a-operator.
template <typename T>
Phasor<T> rotate(Phasor<T> x, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double re = static_cast<double>(x.re), im = static_cast<double>(x.im);
  return {T(re * c - im * s), T(re * s + im * c)};
}

template <typename T>
void expect_near(const Phasor<T>& x, const Phasor<T>& y, T eps) {
  EXPECT_NEAR(x.re, y.re, eps);
  EXPECT_NEAR(x.im, y.im, eps);
}

TYPED_TEST(FortescueTest, BalancedPositiveSetHasOnlyPositiveSequence) {
  using T = TypeParam;
  const double two_pi_3 = 2.0 * test::kPiD / 3.0;
  const Phasor<T> a = phasor_from_polar(T(5), T(0.3));
  const SequenceComponents<T> s = fortescue(a, rotate(a, -two_pi_3), rotate(a, two_pi_3));
  expect_near(s.positive, a, 10 * tol<T>());
  EXPECT_NEAR(magnitude(s.negative), T(0), 10 * tol<T>());
  EXPECT_NEAR(magnitude(s.zero), T(0), 10 * tol<T>());
}

TYPED_TEST(FortescueTest, BalancedNegativeSetHasOnlyNegativeSequence) {
  using T = TypeParam;
  const double two_pi_3 = 2.0 * test::kPiD / 3.0;
  const Phasor<T> a = phasor_from_polar(T(2), T(-1.1));
  const SequenceComponents<T> s = fortescue(a, rotate(a, two_pi_3), rotate(a, -two_pi_3));  // a -> c -> b
  expect_near(s.negative, a, 10 * tol<T>());
  EXPECT_NEAR(magnitude(s.positive), T(0), 10 * tol<T>());
  EXPECT_NEAR(magnitude(s.zero), T(0), 10 * tol<T>());
}

// Build an unbalanced set from chosen sequence phasors: positive set (b lags 120), negative set (b leads
// 120), zero set (in phase); Fortescue must return exactly the chosen phasors.
TYPED_TEST(FortescueTest, RecoversSequencesOfConstructedUnbalancedSet) {
  using T = TypeParam;
  const double two_pi_3 = 2.0 * test::kPiD / 3.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> mag(0.0, 10.0), ang(-test::kPiD, test::kPiD);
  for (int i = 0; i < 200; ++i) {
    const Phasor<T> zp = phasor_from_polar(T(mag(rng)), T(ang(rng)));
    const Phasor<T> pp = phasor_from_polar(T(mag(rng)), T(ang(rng)));
    const Phasor<T> np = phasor_from_polar(T(mag(rng)), T(ang(rng)));
    const Phasor<T> a = zp + pp + np;
    const Phasor<T> b = zp + rotate(pp, -two_pi_3) + rotate(np, two_pi_3);
    const Phasor<T> c = zp + rotate(pp, two_pi_3) + rotate(np, -two_pi_3);
    const SequenceComponents<T> s = fortescue(a, b, c);
    expect_near(s.zero, zp, 100 * tol<T>());
    expect_near(s.positive, pp, 100 * tol<T>());
    expect_near(s.negative, np, 100 * tol<T>());
  }
}

TYPED_TEST(FortescueTest, InverseThenForwardIsIdentity) {
  using T = TypeParam;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int i = 0; i < 200; ++i) {
    const SequenceComponents<T> s{{T(u(rng)), T(u(rng))}, {T(u(rng)), T(u(rng))}, {T(u(rng)), T(u(rng))}};
    const SequenceComponents<T> r = fortescue(inverse_fortescue(s));
    expect_near(r.zero, s.zero, 50 * tol<T>());
    expect_near(r.positive, s.positive, 50 * tol<T>());
    expect_near(r.negative, s.negative, 50 * tol<T>());
  }
}

// A single-phase-open fault (phase c current zero, a = -b) splits equally into positive and negative
// sequence of magnitude |a|/sqrt(3), no zero sequence: a textbook result computed by hand.
TYPED_TEST(FortescueTest, OpenPhaseFaultSplitsIntoEqualPositiveAndNegative) {
  using T = TypeParam;
  const Phasor<T> a{T(3), T(0)};
  const SequenceComponents<T> s = fortescue(a, Phasor<T>{T(-3), T(0)}, Phasor<T>{});
  EXPECT_NEAR(magnitude(s.positive), T(3.0 / std::sqrt(3.0)), 10 * tol<T>());
  EXPECT_NEAR(magnitude(s.negative), T(3.0 / std::sqrt(3.0)), 10 * tol<T>());
  EXPECT_NEAR(magnitude(s.zero), T(0), 10 * tol<T>());
}

}  // namespace
}  // namespace focrt::foc
