#include "focrt/foc/transforms.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(TransformsTest);

TYPED_TEST(TransformsTest, ClarkeThreePhaseThenInverseIsIdentity) {
  using T = TypeParam;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    const Abc<T> x{T(u(rng)), T(u(rng)), T(u(rng))};
    const Abc<T> y = inverse_clarke(clarke(x));
    EXPECT_NEAR(y.a, x.a, 10 * tol<T>());
    EXPECT_NEAR(y.b, x.b, 10 * tol<T>());
    EXPECT_NEAR(y.c, x.c, 10 * tol<T>());
  }
}

TYPED_TEST(TransformsTest, InverseClarkeThenClarkeIsIdentity) {
  using T = TypeParam;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    const AlphaBetaZero<T> x{T(u(rng)), T(u(rng)), T(u(rng))};
    const AlphaBetaZero<T> y = clarke(inverse_clarke(x));
    EXPECT_NEAR(y.alpha, x.alpha, 10 * tol<T>());
    EXPECT_NEAR(y.beta, x.beta, 10 * tol<T>());
    EXPECT_NEAR(y.zero, x.zero, 10 * tol<T>());
  }
}

TYPED_TEST(TransformsTest, TwoPhaseClarkeEqualsThreePhaseWhenPhasesSumToZero) {
  using T = TypeParam;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = u(rng), b = u(rng);
    const AlphaBeta<T> two = clarke(T(a), T(b));
    const AlphaBetaZero<T> three = clarke(Abc<T>{T(a), T(b), T(-a - b)});
    EXPECT_NEAR(two.alpha, three.alpha, 10 * tol<T>());
    EXPECT_NEAR(two.beta, three.beta, 10 * tol<T>());
    EXPECT_NEAR(three.zero, T(0), 10 * tol<T>());
  }
}

TYPED_TEST(TransformsTest, ZeroSequenceIsSeparatedFromAlphaBeta) {
  using T = TypeParam;
  const AlphaBetaZero<T> y = clarke(Abc<T>{T(2), T(2), T(2)});
  EXPECT_NEAR(y.alpha, T(0), tol<T>());
  EXPECT_NEAR(y.beta, T(0), tol<T>());
  EXPECT_NEAR(y.zero, T(2), tol<T>());
}

TYPED_TEST(TransformsTest, ParkThenInverseParkIsIdentity) {
  using T = TypeParam;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::uniform_real_distribution<double> th(-20.0, 20.0);
  for (int i = 0; i < 1000; ++i) {
    const AlphaBeta<T> x{T(u(rng)), T(u(rng))};
    const T theta = T(th(rng));
    const AlphaBeta<T> y = inverse_park(park(x, theta), theta);
    EXPECT_NEAR(y.alpha, x.alpha, 10 * tol<T>());
    EXPECT_NEAR(y.beta, x.beta, 10 * tol<T>());
  }
}

TYPED_TEST(TransformsTest, ParkPreservesMagnitude) {
  using T = TypeParam;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    const AlphaBeta<T> x{T(u(rng)), T(u(rng))};
    EXPECT_NEAR(magnitude(park(x, T(u(rng)))), magnitude(x), 10 * tol<T>());
  }
}

// A balanced set x_a = X cos(theta + phi), ... seen from a frame at theta is the constant (X cos phi,
// X sin phi): dq values are peak phase amplitudes, for every theta.
TYPED_TEST(TransformsTest, BalancedSinusoidsGiveConstantDqOfPeakAmplitude) {
  using T = TypeParam;
  const double x_peak = 7.5;
  for (const double phi : {0.0, 0.4, test::kPiD / 2.0, -2.0}) {
    for (int k = 0; k <= 720; ++k) {
      const double theta = -2.0 * test::kPiD + k * (4.0 * test::kPiD / 720.0);
      const auto s = test::balanced<T>(x_peak, theta + phi);
      const Dq<T> dq = park(clarke(s.a, s.b), T(theta));
      EXPECT_NEAR(dq.d, T(x_peak * std::cos(phi)), T(20 * x_peak) * tol<T>());
      EXPECT_NEAR(dq.q, T(x_peak * std::sin(phi)), T(20 * x_peak) * tol<T>());
    }
  }
}

TYPED_TEST(TransformsTest, PhaseAAxisIsAlpha) {
  using T = TypeParam;
  const AlphaBetaZero<T> y = clarke(Abc<T>{T(1), T(-0.5), T(-0.5)});
  EXPECT_NEAR(y.alpha, T(1), tol<T>());
  EXPECT_NEAR(y.beta, T(0), tol<T>());
  // Phase b's axis is at +120 degrees (a -> b -> c counter-clockwise).
  const AlphaBetaZero<T> b = clarke(Abc<T>{T(-0.5), T(1), T(-0.5)});
  EXPECT_NEAR(b.alpha, T(std::cos(2.0 * test::kPiD / 3.0)), tol<T>());
  EXPECT_NEAR(b.beta, T(std::sin(2.0 * test::kPiD / 3.0)), tol<T>());
}

TYPED_TEST(TransformsTest, QAxisLeadsDAxisByNinetyDegrees) {
  using T = TypeParam;
  const double theta = 0.7;
  const AlphaBeta<T> q_dir = inverse_park(Dq<T>{T(0), T(1)}, T(theta));
  EXPECT_NEAR(q_dir.alpha, T(std::cos(theta + test::kPiD / 2.0)), tol<T>());
  EXPECT_NEAR(q_dir.beta, T(std::sin(theta + test::kPiD / 2.0)), tol<T>());
}

// Geometry, not the code's other overload: a stationary vector of magnitude m at angle phi, seen from a
// frame turned by theta, has components (m cos(phi - theta), m sin(phi - theta)). Both Park overloads must
// give exactly that.
TYPED_TEST(TransformsTest, BothParkOverloadsRotateTheVectorIntoTheTurnedFrame) {
  using T = TypeParam;
  const double m = 3.7;
  for (const double phi : {-2.9, -0.4, 0.0, 1.1, 2.6}) {
    for (const double theta : {-3.0, -1.0, 0.0, 0.7, 2.2, 6.0}) {
      const AlphaBeta<T> x{T(m * std::cos(phi)), T(m * std::sin(phi))};
      const double d = m * std::cos(phi - theta);
      const double q = m * std::sin(phi - theta);
      const Dq<T> a = park(x, T(theta));
      const Dq<T> b = park(x, T(std::sin(theta)), T(std::cos(theta)));
      EXPECT_NEAR(a.d, d, 10 * tol<T>());
      EXPECT_NEAR(a.q, q, 10 * tol<T>());
      EXPECT_NEAR(b.d, d, 10 * tol<T>());
      EXPECT_NEAR(b.q, q, 10 * tol<T>());
    }
  }
}

}  // namespace
}  // namespace focrt::foc
