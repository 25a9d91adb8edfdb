#include "focrt/foc/pi.hpp"

#include <vector>

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(PiTest);

template <typename T>
PiConfig<T> config(AntiWindup mode, T lo, T hi) {
  PiConfig<T> c;
  c.kp = T(2);
  c.ki = T(400);
  c.ts_s = T(1e-3);
  c.out_min = lo;
  c.out_max = hi;
  c.anti_windup = mode;
  c.kaw_1_s = T(200);
  return c;
}

template <typename T>
std::vector<double> errors(int n) {
  std::vector<double> e;
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) e.push_back(u(rng));
  return e;
}

// The seed's recurrence written out here: u[n] = u[n-1] + Kp (e[n] - e[n-1]) + Ki Ts e[n].
TYPED_TEST(PiTest, PositionalAndVelocityFormsEqualSeedRecurrenceWhenUnsaturated) {
  using T = TypeParam;
  const T inf = std::numeric_limits<T>::infinity();
  Pi<T> positional(config<T>(AntiWindup::kNone, -inf, inf));
  PiVelocity<T> velocity(config<T>(AntiWindup::kNone, -inf, inf));
  double u = 0.0, e_prev = 0.0;
  for (const double e : errors<T>(500)) {
    u = u + 2.0 * (e - e_prev) + 400.0 * 1e-3 * e;
    e_prev = e;
    EXPECT_NEAR(positional.isr_update(T(e)), T(u), 100 * tol<T>());
    EXPECT_NEAR(velocity.isr_update(T(e)), T(u), 100 * tol<T>());
  }
}

TYPED_TEST(PiTest, OutputNeverLeavesLimits) {
  using T = TypeParam;
  for (const AntiWindup mode : {AntiWindup::kNone, AntiWindup::kConditional, AntiWindup::kBackCalculation}) {
    Pi<T> pi(config<T>(mode, T(-0.5), T(0.8)));
    for (const double e : errors<T>(2000)) {
      const T u = pi.isr_update(T(10 * e), T(0.3));
      EXPECT_GE(u, T(-0.5));
      EXPECT_LE(u, T(0.8));
    }
  }
}

TYPED_TEST(PiTest, WithoutAntiWindupIntegratorKeepsGrowingWhileSaturated) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kNone, T(-1), T(1)));
  for (int i = 0; i < 100; ++i) pi.isr_update(T(1));
  EXPECT_TRUE(pi.saturated());
  EXPECT_NEAR(pi.integrator(), T(100 * 400 * 1e-3), 100 * tol<T>());
}

TYPED_TEST(PiTest, ConditionalIntegrationFreezesWhileSaturatedInErrorDirection) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kConditional, T(-1), T(1)));
  // kp e = 0.2, so the output saturates once the integrator passes 0.8.
  for (int i = 0; i < 100; ++i) pi.isr_update(T(0.1));
  EXPECT_TRUE(pi.saturated());
  const T frozen = pi.integrator();
  EXPECT_LE(frozen, T(0.8) + T(0.04) + tol<T>());  // at most one step (Ki Ts e = 0.04) past the limit
  for (int i = 0; i < 100; ++i) pi.isr_update(T(0.1));
  EXPECT_EQ(pi.integrator(), frozen);
  // An error of the other sign integrates again at once.
  pi.isr_update(T(-0.1));
  EXPECT_NEAR(pi.integrator(), frozen - T(0.04), 10 * tol<T>());
}

// Back-calculation written out here: I += Ki Ts e + Kaw Ts (clamp(u) - u), u = Kp e + I + Ki Ts e.
TYPED_TEST(PiTest, BackCalculationFollowsItsRecurrence) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kBackCalculation, T(-0.3), T(0.3)));
  double integ = 0.0;
  for (const double e0 : errors<T>(500)) {
    const double e = 3.0 * e0;
    const double i_new = integ + 400.0 * 1e-3 * e;
    const double u = 2.0 * e + i_new;
    const double uc = std::clamp(u, -0.3, 0.3);
    integ = i_new + 200.0 * 1e-3 * (uc - u);
    EXPECT_NEAR(pi.isr_update(T(e)), T(uc), 100 * tol<T>());
    EXPECT_NEAR(pi.integrator(), T(integ), 100 * tol<T>());
  }
}

// Under a constant error while saturated the back-calculated integrator settles where integration and the
// tracking term balance. With u = Kp e + (I + Ki Ts e) (integrate, then output):
// Ki e + Kaw (hi - Kp e - I - Ki Ts e) = 0  =>  I = hi - Kp e - Ki Ts e + Ki e / Kaw.
TYPED_TEST(PiTest, BackCalculationHoldsIntegratorAtTrackingEquilibrium) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kBackCalculation, T(-1), T(1)));
  for (int i = 0; i < 5000; ++i) pi.isr_update(T(0.5));
  EXPECT_NEAR(pi.integrator(), T(1.0 - 2.0 * 0.5 - 400.0 * 1e-3 * 0.5 + 400.0 * 0.5 / 200.0), 1e-3);
}

template <typename T>
int steps_to_leave_saturation(AntiWindup mode) {
  Pi<T> pi(config<T>(mode, T(-1), T(1)));
  for (int i = 0; i < 1000; ++i) pi.isr_update(T(0.5));
  for (int i = 1; i < 100000; ++i) {
    if (pi.isr_update(T(-0.1)) < T(1)) return i;
  }
  return 100000;
}

TYPED_TEST(PiTest, AntiWindupLeavesSaturationSoonerAfterErrorReverses) {
  using T = TypeParam;
  const int none = steps_to_leave_saturation<T>(AntiWindup::kNone);
  const int conditional = steps_to_leave_saturation<T>(AntiWindup::kConditional);
  const int back = steps_to_leave_saturation<T>(AntiWindup::kBackCalculation);
  // Without anti-windup the integrator holds 200 units (1000 * 0.2) and unwinds at 0.04 per step.
  EXPECT_GT(none, 4000);
  EXPECT_LT(conditional, 30);
  EXPECT_LT(back, 30);
}

TYPED_TEST(PiTest, LimitsCanChangeEveryStep) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kBackCalculation, T(-1), T(1)));
  EXPECT_EQ(pi.isr_update(T(5), T(0), T(-0.25), T(0.25)), T(0.25));
  EXPECT_EQ(pi.isr_update(T(5), T(0), T(-0.5), T(0.5)), T(0.5));
  EXPECT_EQ(pi.isr_update(T(-5), T(0), T(-0.1), T(0.1)), T(-0.1));
}

TYPED_TEST(PiTest, FeedForwardAddsBeforeTheClamp) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kNone, T(-1), T(1)));
  EXPECT_NEAR(pi.isr_update(T(0), T(0.7)), T(0.7), tol<T>());
  EXPECT_FALSE(pi.saturated());
  EXPECT_EQ(pi.isr_update(T(0), T(1.7)), T(1));
  EXPECT_TRUE(pi.saturated());
}

TYPED_TEST(PiTest, NanErrorLeavesIntegratorUntouched) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kBackCalculation, T(-1), T(1)));
  pi.isr_update(T(0.1));
  const T before = pi.integrator();
  const T out = pi.isr_update(std::numeric_limits<T>::quiet_NaN(), T(0.2));
  EXPECT_EQ(pi.integrator(), before);
  EXPECT_EQ(out, T(0.2));
}

TYPED_TEST(PiTest, ResetPreloadsIntegrator) {
  using T = TypeParam;
  Pi<T> pi(config<T>(AntiWindup::kNone, T(-1), T(1)));
  pi.isr_update(T(0.3));
  pi.reset(T(0.25));
  EXPECT_EQ(pi.integrator(), T(0.25));
  EXPECT_NEAR(pi.isr_update(T(0)), T(0.25), tol<T>());
}

TYPED_TEST(PiTest, VelocityFormWithClampedStateDoesNotWindUp) {
  using T = TypeParam;
  PiVelocity<T> clamped(config<T>(AntiWindup::kNone, T(-1), T(1)), true);
  PiVelocity<T> unclamped(config<T>(AntiWindup::kNone, T(-1), T(1)), false);
  for (int i = 0; i < 1000; ++i) {
    clamped.isr_update(T(0.5));
    unclamped.isr_update(T(0.5));
  }
  EXPECT_LT(clamped.isr_update(T(-0.1)), T(1));
  EXPECT_EQ(unclamped.isr_update(T(-0.1)), T(1));
}

}  // namespace
}  // namespace focrt::foc
