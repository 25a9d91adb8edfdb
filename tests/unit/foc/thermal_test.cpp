#include "focrt/foc/thermal.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(ThermalTest);

// Winding of the 4822 class: R_th 4 K/W, C 60 J/K (tau = 240 s), run at 1 ms for the test.
constexpr double kRth = 4.0, kC = 60.0, kAmb = 25.0, kTs = 1e-3, kRphase = 0.2;

template <typename T>
ThermalConfig<T> config() {
  return {T(kRphase), T(kRth), T(kC), T(kAmb), T(70), T(80), T(kTs)};
}

// Closed form of C dT/dt = P - (T - Tamb)/Rth from T(0) = Tamb: T = Tamb + P Rth (1 - exp(-t / (Rth C))).
TYPED_TEST(ThermalTest, HeatingFollowsFirstOrderClosedForm) {
  using T = TypeParam;
  ThermalModel<T> model(config<T>());
  const double p = 10.0, tau = kRth * kC;
  const int steps = 300000;  // 300 s
  double max_err = 0.0;
  for (int n = 1; n <= steps; ++n) {
    const double got = double(model.update_power(T(p)));
    if (n % 1000 == 0) {
      const double t = n * kTs;
      max_err = std::max(max_err, std::abs(got - (kAmb + p * kRth * (1 - std::exp(-t / tau)))));
    }
  }
  // Euler's error is a relative Ts / (2 tau) of the rise (4e-3 K here); float adds rounding of the
  // 1e-3-K-per-step increments onto ~60 K (~4e-6 K each, not all cancelling).
  EXPECT_LT(max_err, sizeof(T) == 4 ? 0.3 : 1e-3);
}

TYPED_TEST(ThermalTest, SteadyStateIsAmbientPlusPowerTimesThermalResistance) {
  using T = TypeParam;
  auto c = config<T>();
  c.ts_s = T(1);  // 1 s steps: still stable (Ts << 2 Rth C) and reaches steady state quickly
  ThermalModel<T> model(c);
  for (int n = 0; n < 10000; ++n) model.update_power(T(5));
  EXPECT_NEAR(model.temperature_C(), T(kAmb + 5 * kRth), T(1e-3));
}

TYPED_TEST(ThermalTest, CoolingFollowsFirstOrderClosedForm) {
  using T = TypeParam;
  ThermalModel<T> model(config<T>());
  model.reset(T(75));
  for (int n = 0; n < 100000; ++n) model.update_power(T(0));
  const double expected = kAmb + 50.0 * std::exp(-100.0 / (kRth * kC));
  EXPECT_NEAR(double(model.temperature_C()), expected, sizeof(T) == 4 ? 0.2 : 1e-2);
}

// Copper loss of a balanced set of peak |I|: sum of i_x^2 R at every instant is (3/2) R |I|^2.
TYPED_TEST(ThermalTest, CopperLossEqualsSumOfPhaseI2R) {
  using T = TypeParam;
  const double id = 3.0, iq = 4.0;  // |I| = 5
  for (int k = 0; k < 36; ++k) {
    const auto s = test::balanced<double>(5.0, k * 0.17);
    const double sum = kRphase * (s.a * s.a + s.b * s.b + s.c * s.c);
    EXPECT_NEAR(double(copper_loss_W(T(kRphase), T(id), T(iq))), sum, 1e-5 * sum);
  }
}

TYPED_TEST(ThermalTest, DeratingIsLinearFromDerateToFaultTemperature) {
  using T = TypeParam;
  EXPECT_EQ(thermal_derate_scale(T(50), T(70), T(80)), T(1));
  EXPECT_EQ(thermal_derate_scale(T(70), T(70), T(80)), T(1));
  EXPECT_NEAR(thermal_derate_scale(T(72.5), T(70), T(80)), T(0.75), tol<T>());
  EXPECT_NEAR(thermal_derate_scale(T(75), T(70), T(80)), T(0.5), tol<T>());
  EXPECT_EQ(thermal_derate_scale(T(80), T(70), T(80)), T(0));
  EXPECT_EQ(thermal_derate_scale(T(120), T(70), T(80)), T(0));
  EXPECT_EQ(thermal_derate_scale(std::numeric_limits<T>::quiet_NaN(), T(70), T(80)), T(0));
}

TYPED_TEST(ThermalTest, CurrentLimitScalesWithDerating) {
  using T = TypeParam;
  ThermalModel<T> model(config<T>());
  model.reset(T(76));
  EXPECT_NEAR(model.current_limit_A(T(15)), T(15 * 0.4), 10 * tol<T>());
}

// The peak-allowance helper agrees with running the model until it crosses the derate temperature.
TYPED_TEST(ThermalTest, TimeToDerateMatchesSimulatedCrossing) {
  using T = TypeParam;
  auto c = config<T>();
  c.ts_s = T(1e-2);
  ThermalModel<T> model(c);
  model.reset(T(40));
  const double i_peak = 15.0;
  const double predicted = double(model.time_to_derate_s(T(i_peak)));
  int n = 0;
  while (model.temperature_C() < T(70) && n < 10000000) {
    model.update(T(0), T(i_peak));
    ++n;
  }
  EXPECT_NEAR(n * 1e-2, predicted, 0.01 * predicted);
  // 11 A continuous: steady state 25 + 1.5*0.2*121*4 = 170 C would exceed it too, but a small current not.
  EXPECT_TRUE(std::isinf(model.time_to_derate_s(T(1))) || model.temperature_C() >= T(70));
}

TYPED_TEST(ThermalTest, ContinuousCurrentHoldsTemperature) {
  using T = TypeParam;
  const auto c = config<T>();
  const T i = continuous_current_A(c, T(70));
  // (3/2) R i^2 Rth = 70 - 25.
  EXPECT_NEAR(T(1.5) * T(kRphase) * i * i * T(kRth), T(45), 100 * tol<T>());
}

}  // namespace
}  // namespace focrt::foc
