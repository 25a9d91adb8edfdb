#include "focrt/foc/fast_trig.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

FOCRT_FOC_SCALAR_TEST_SUITE(FastTrigTest);

// The header's stated bound: 1e-6 for |theta| <= 1000 rad (float) and 1e5 rad (double).
TYPED_TEST(FastTrigTest, SinCosWithinStatedBoundOverDenseSweep) {
  using T = TypeParam;
  const double range = sizeof(T) == 4 ? 1000.0 : 1e5;
  const int n = 2000001;
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const T theta = T(-range + 2.0 * range * k / (n - 1));
    const SinCos<T> sc = fast_sin_cos(theta);
    const double th = static_cast<double>(theta);  // the exact input the function saw
    worst =
        std::max({worst, std::abs(double(sc.sin) - std::sin(th)), std::abs(double(sc.cos) - std::cos(th))});
  }
  EXPECT_LE(worst, 1e-6);
}

TYPED_TEST(FastTrigTest, SinCosWithinStatedBoundOverOneTurnFinely) {
  using T = TypeParam;
  double worst = 0.0;
  for (int k = -1000000; k <= 1000000; ++k) {
    const T theta = T(k * (4.0 * test::kPiD / 2000000.0));
    const SinCos<T> sc = fast_sin_cos(theta);
    const double th = static_cast<double>(theta);
    worst =
        std::max({worst, std::abs(double(sc.sin) - std::sin(th)), std::abs(double(sc.cos) - std::cos(th))});
  }
  EXPECT_LE(worst, 1e-6);
}

TYPED_TEST(FastTrigTest, Atan2WithinStatedBoundOverAllDirections) {
  using T = TypeParam;
  double worst = 0.0;
  for (const double r : {1e-3, 1.0, 1e3}) {
    for (int k = 0; k < 200000; ++k) {
      const double a = -test::kPiD + 2.0 * test::kPiD * (k + 0.5) / 200000.0;
      const T y = T(r * std::sin(a)), x = T(r * std::cos(a));
      const double exact = std::atan2(double(y), double(x));
      worst = std::max(worst, std::abs(std::remainder(double(fast_atan2(y, x)) - exact, 2 * test::kPiD)));
    }
  }
  EXPECT_LE(worst, 2e-5);
}

TYPED_TEST(FastTrigTest, Atan2AxesAndOrigin) {
  using T = TypeParam;
  EXPECT_EQ(fast_atan2(T(0), T(0)), T(0));
  EXPECT_NEAR(fast_atan2(T(1), T(0)), T(test::kPiD / 2), T(2e-5));
  EXPECT_NEAR(fast_atan2(T(-1), T(0)), T(-test::kPiD / 2), T(2e-5));
  EXPECT_NEAR(fast_atan2(T(0), T(-1)), T(test::kPiD), T(2e-5));
  EXPECT_NEAR(fast_atan2(T(0), T(1)), T(0), T(2e-5));
}

// fast_sin_cos_turns: the header's bound, 1e-6, for |turns| <= 1e4 (the sweep steps 0.01 turn plus an
// irrational offset, so every quadrant and both signs are met), and one turn finely.
TYPED_TEST(FastTrigTest, SinCosOfTurnsWithinStatedBound) {
  using T = TypeParam;
  double worst = 0.0;
  for (int k = -1000000; k <= 1000000; ++k) {
    const T turns = T(k * 0.01 + 0.0031415926);
    const SinCos<T> sc = fast_sin_cos_turns(turns);
    const double th = 2.0 * test::kPiD * static_cast<double>(turns);  // the exact input the function saw
    worst =
        std::max({worst, std::abs(double(sc.sin) - std::sin(th)), std::abs(double(sc.cos) - std::cos(th))});
  }
  for (int k = -1000000; k <= 1000000; ++k) {
    const T turns = T(k / 1000000.0);
    const SinCos<T> sc = fast_sin_cos_turns(turns);
    const double th = 2.0 * test::kPiD * static_cast<double>(turns);
    worst =
        std::max({worst, std::abs(double(sc.sin) - std::sin(th)), std::abs(double(sc.cos) - std::cos(th))});
  }
  EXPECT_LE(worst, 1e-6);
}

}  // namespace
}  // namespace focrt::foc
