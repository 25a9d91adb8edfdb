#include "focrt/foc/power.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(PowerTest);

TYPED_TEST(PowerTest, AlphaBetaPowerEqualsSumOfPhasePowers) {
  using T = TypeParam;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    // Three-wire (star, no neutral): each set sums to zero.
    const double va = u(rng), vb = u(rng), ia = u(rng), ib = u(rng);
    const Abc<T> v{T(va), T(vb), T(-va - vb)};
    const Abc<T> cur{T(ia), T(ib), T(-ia - ib)};
    const double sum = va * ia + vb * ib + (-va - vb) * (-ia - ib);
    const InstantaneousPower<T> s = instantaneous_power(clarke(v.a, v.b), clarke(cur.a, cur.b));
    EXPECT_NEAR(s.p_W, T(sum), 1000 * tol<T>());
  }
}

TYPED_TEST(PowerTest, AlphaBetaZeroPowerIncludesZeroSequence) {
  using T = TypeParam;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    const double va = u(rng), vb = u(rng), vc = u(rng), ia = u(rng), ib = u(rng), ic = u(rng);
    const double sum = va * ia + vb * ib + vc * ic;
    const InstantaneousPower<T> s =
        instantaneous_power(clarke(Abc<T>{T(va), T(vb), T(vc)}), clarke(Abc<T>{T(ia), T(ib), T(ic)}));
    EXPECT_NEAR(s.p_W, T(sum), 1000 * tol<T>());
  }
}

TYPED_TEST(PowerTest, DqPowerEqualsAlphaBetaPower) {
  using T = TypeParam;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    const AlphaBeta<T> v{T(u(rng)), T(u(rng))}, cur{T(u(rng)), T(u(rng))};
    const T theta = T(u(rng));
    const InstantaneousPower<T> ab = instantaneous_power(v, cur);
    const InstantaneousPower<T> dq = instantaneous_power(park(v, theta), park(cur, theta));
    EXPECT_NEAR(dq.p_W, ab.p_W, 1000 * tol<T>());
    EXPECT_NEAR(dq.q_var, ab.q_var, 1000 * tol<T>());
  }
}

// Balanced sinusoids, current lagging voltage by phi: P = 3 Vrms Irms cos(phi), Q = 3 Vrms Irms sin(phi).
TYPED_TEST(PowerTest, BalancedSetGivesThreeTimesRmsProductAtEveryInstant) {
  using T = TypeParam;
  const double vpk = 12.0, ipk = 3.0, phi = 0.6;
  for (int k = 0; k < 360; ++k) {
    const double th = k * test::kPiD / 180.0;
    const auto v = test::balanced<T>(vpk, th);
    const auto cur = test::balanced<T>(ipk, th - phi);
    const InstantaneousPower<T> s = instantaneous_power(clarke(v.a, v.b), clarke(cur.a, cur.b));
    EXPECT_NEAR(s.p_W, T(3.0 * (vpk / std::sqrt(2.0)) * (ipk / std::sqrt(2.0)) * std::cos(phi)),
                1000 * tol<T>());
    EXPECT_NEAR(s.q_var, T(3.0 * (vpk / std::sqrt(2.0)) * (ipk / std::sqrt(2.0)) * std::sin(phi)),
                1000 * tol<T>());
  }
}

// The seed's section-7 alpha-beta formula without 3/2 reads two thirds of the real power under
// amplitude-invariant scaling.
TYPED_TEST(PowerTest, SeedUnscaledAlphaBetaFormulaReadsTwoThirds) {
  using T = TypeParam;
  const auto v = test::balanced<T>(10.0, 0.2);
  const auto cur = test::balanced<T>(2.0, 0.2);
  const T sum = v.a * cur.a + v.b * cur.b + v.c * cur.c;
  const InstantaneousPower<T> seed =
      instantaneous_power_seed_unscaled(clarke(v.a, v.b), clarke(cur.a, cur.b));
  EXPECT_NEAR(seed.p_W, T(2) / T(3) * sum, 1000 * tol<T>());
}

}  // namespace
}  // namespace focrt::foc
