#include "focrt/foc/current_loop.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(CurrentLoopTest);

constexpr double kR = 0.1, kLd = 25e-6, kLq = 35e-6, kLambda = 0.004, kTs = 25e-6, kVbus = 24.0;

template <typename T>
CurrentLoopConfig<T> config(AntiWindup mode = AntiWindup::kBackCalculation) {
  auto c = current_loop_config_from_bandwidth(T(kR), T(kLd), T(kLq), T(kLambda), T(kTs), T(2000));
  EXPECT_TRUE(c.has_value());
  c->anti_windup = mode;
  return *c;
}

TYPED_TEST(CurrentLoopTest, VoltageNeverExceedsLimit) {
  using T = TypeParam;
  CurrentLoop<T> loop(config<T>());
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-50.0, 50.0), w(-5000.0, 5000.0);
  const double vmax = kVbus / std::sqrt(3.0);
  for (int i = 0; i < 5000; ++i) {
    const auto out =
        loop.isr_update(Dq<T>{T(u(rng)), T(u(rng))}, Dq<T>{T(u(rng)), T(u(rng))}, T(w(rng)), T(kVbus));
    EXPECT_LE(std::hypot(double(out.v_V.d), double(out.v_V.q)), vmax * (1 + 1e-6));
    EXPECT_NEAR(out.v_limit_V, T(vmax), T(vmax) * tol<T>());
  }
}

// The common path (isr_update with finite inputs) and the checked step give the same voltages, saturation
// flags and integrators, inside the voltage limit and on it, over a run where both keep their own state.
TYPED_TEST(CurrentLoopTest, CommonPathMatchesTheCheckedStep) {
  using T = TypeParam;
  CurrentLoop<T> common(config<T>());
  CurrentLoop<T> checked(config<T>());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> small(-2.0, 2.0), large(-80.0, 80.0), w(-3000.0, 3000.0);
  const T vmax = T(kVbus / std::sqrt(3.0));
  int saturated_steps = 0;
  for (int i = 0; i < 4000; ++i) {
    const bool big = (i / 200) % 2 == 1;  // alternating stretches inside and on the limit
    const Dq<T> ref{T(big ? large(rng) : small(rng)), T(big ? large(rng) : small(rng))};
    const Dq<T> meas{T(small(rng)), T(small(rng))};
    const T omega = T(w(rng));
    const auto a = common.isr_update(ref, meas, omega, T(kVbus));
    const auto b = checked.isr_update_checked(ref, meas, omega, T(kVbus));
    ASSERT_NEAR(a.v_V.d, b.v_V.d, 10 * vmax * tol<T>()) << i;
    ASSERT_NEAR(a.v_V.q, b.v_V.q, 10 * vmax * tol<T>()) << i;
    ASSERT_EQ(a.saturated, b.saturated) << i;
    ASSERT_EQ(a.v_limit_V, b.v_limit_V) << i;
    ASSERT_NEAR(common.pi_d().integrator(), checked.pi_d().integrator(), 10 * vmax * tol<T>()) << i;
    ASSERT_NEAR(common.pi_q().integrator(), checked.pi_q().integrator(), 10 * vmax * tol<T>()) << i;
    saturated_steps += a.saturated ? 1 : 0;
  }
  EXPECT_GT(saturated_steps, 500);   // the limit was exercised
  EXPECT_LT(saturated_steps, 3500);  // and so was the inside
}

TYPED_TEST(CurrentLoopTest, DAxisGetsPriorityWhenBothAxesSaturate) {
  using T = TypeParam;
  CurrentLoop<T> loop(config<T>());
  const auto out = loop.isr_update(Dq<T>{T(-1000), T(1000)}, Dq<T>{}, T(0), T(kVbus));
  EXPECT_TRUE(out.saturated);
  EXPECT_NEAR(out.v_V.d, T(-kVbus / std::sqrt(3.0)), 10 * tol<T>());
  EXPECT_NEAR(out.v_V.q, T(0), 10 * tol<T>());
}

TYPED_TEST(CurrentLoopTest, QAxisGetsWhatIsLeftOfTheCircle) {
  using T = TypeParam;
  CurrentLoop<T> loop(config<T>());
  // kp_d = 2 pi 2000 Ld = 0.314 V/A: a 20 A d error asks for ~6.3 V; q asks for far more than the limit.
  const auto out = loop.isr_update(Dq<T>{T(20), T(1000)}, Dq<T>{}, T(0), T(kVbus));
  const double vmax = kVbus / std::sqrt(3.0);
  const double vd = double(out.v_V.d);
  EXPECT_GT(vd, 5.0);
  EXPECT_LT(vd, vmax);
  EXPECT_NEAR(double(out.v_V.q), std::sqrt(vmax * vmax - vd * vd), 1e-4);
  EXPECT_TRUE(out.saturated);
}

TYPED_TEST(CurrentLoopTest, MaxVoltageRatioScalesTheLimit) {
  using T = TypeParam;
  auto c = config<T>();
  c.max_voltage_ratio = T(0.9);
  CurrentLoop<T> loop(c);
  const auto out = loop.isr_update(Dq<T>{T(0), T(1000)}, Dq<T>{}, T(0), T(kVbus));
  EXPECT_NEAR(out.v_V.q, T(0.9 * kVbus / std::sqrt(3.0)), 10 * tol<T>());
}

// With zero error the output is exactly the feed-forward, which must be the speed terms of the dq model:
// v_d - R i_d = -w Lq i_q, v_q - R i_q = w Ld i_d + w lambda (docs/conventions.md).
TYPED_TEST(CurrentLoopTest, DecouplingFeedForwardEqualsModelSpeedTerms) {
  using T = TypeParam;
  CurrentLoop<T> loop(config<T>());
  const double id = -3.0, iq = 8.0, w = 1500.0;
  const auto out = loop.isr_update(Dq<T>{T(id), T(iq)}, Dq<T>{T(id), T(iq)}, T(w), T(kVbus));
  EXPECT_FALSE(out.saturated);
  EXPECT_NEAR(double(out.v_V.d), -w * kLq * iq, 1e-4);
  EXPECT_NEAR(double(out.v_V.q), w * kLd * id + w * kLambda, 1e-4);
}

TYPED_TEST(CurrentLoopTest, NoFeedForwardWhenDecouplingDisabled) {
  using T = TypeParam;
  auto c = config<T>();
  c.decoupling = false;
  CurrentLoop<T> loop(c);
  const auto out = loop.isr_update(Dq<T>{T(-3), T(8)}, Dq<T>{T(-3), T(8)}, T(1500), T(kVbus));
  EXPECT_EQ(out.v_V.d, T(0));
  EXPECT_EQ(out.v_V.q, T(0));
}

TYPED_TEST(CurrentLoopTest, ZeroOrInvalidBusGivesZeroVoltage) {
  using T = TypeParam;
  CurrentLoop<T> loop(config<T>());
  for (const T vbus : {T(0), T(-3), std::numeric_limits<T>::quiet_NaN()}) {
    const auto out = loop.isr_update(Dq<T>{T(0), T(10)}, Dq<T>{}, T(100), vbus);
    EXPECT_EQ(out.v_V.d, T(0));
    EXPECT_EQ(out.v_V.q, T(0));
    EXPECT_EQ(out.v_limit_V, T(0));
  }
}

// Saturated for a long time with back-calculation, the q integrator stays bounded (it tracks the limit);
// without anti-windup it grows with every step.
TYPED_TEST(CurrentLoopTest, AntiWindupBoundsIntegratorUnderVoltageLimit) {
  using T = TypeParam;
  CurrentLoop<T> back(config<T>(AntiWindup::kBackCalculation));
  CurrentLoop<T> none(config<T>(AntiWindup::kNone));
  for (int i = 0; i < 4000; ++i) {
    back.isr_update(Dq<T>{T(0), T(100)}, Dq<T>{}, T(0), T(kVbus));
    none.isr_update(Dq<T>{T(0), T(100)}, Dq<T>{}, T(0), T(kVbus));
  }
  const double vmax = kVbus / std::sqrt(3.0);
  const double kp = 2 * test::kPiD * 2000 * kLq, ki = 2 * test::kPiD * 2000 * kR;
  // Back-calculation equilibrium (see PiTest), Kaw = ki/kp: I = Vmax - kp e - ki Ts e + ki e / Kaw.
  EXPECT_NEAR(double(back.pi_q().integrator()), vmax - kp * 100 - ki * kTs * 100 + ki * 100 / (ki / kp),
              1e-3 * vmax);
  EXPECT_NEAR(double(none.pi_q().integrator()), 4000 * ki * kTs * 100, 1e-3 * 4000 * ki * kTs * 100);
}

// On an RL plant per axis at standstill (exact discretisation here, one period of delay) the loop
// settles on the reference with zero error: the integrator removes the resistive drop.
TYPED_TEST(CurrentLoopTest, SettlesOnReferenceOnRlPlant) {
  using T = TypeParam;
  CurrentLoop<T> loop(config<T>());
  const double ad = std::exp(-kR * kTs / kLd), bd = (1 - ad) / kR;
  const double aq = std::exp(-kR * kTs / kLq), bq = (1 - aq) / kR;
  double id = 0, iq = 0, vd_prev = 0, vq_prev = 0;
  for (int n = 0; n < 4000; ++n) {
    const auto out = loop.isr_update(Dq<T>{T(-2), T(10)}, Dq<T>{T(id), T(iq)}, T(0), T(kVbus));
    id = ad * id + bd * vd_prev;
    iq = aq * iq + bq * vq_prev;
    vd_prev = double(out.v_V.d);
    vq_prev = double(out.v_V.q);
  }
  EXPECT_NEAR(id, -2.0, 1e-3);
  EXPECT_NEAR(iq, 10.0, 1e-3);
  EXPECT_NEAR(vq_prev, kR * 10.0, 1e-3);
}

TYPED_TEST(CurrentLoopTest, DelayCompensationAdvancesAngleByOneAndAHalfPeriods) {
  using T = TypeParam;
  EXPECT_NEAR(delay_compensated_angle_rad(T(1), T(2000), T(kTs)), T(1 + 2000 * 1.5 * kTs), 10 * tol<T>());
  EXPECT_EQ(delay_compensated_angle_rad(T(1), T(2000), T(kTs), T(0)), T(1));
}

TYPED_TEST(CurrentLoopTest, InvalidPlantGivesNoConfig) {
  using T = TypeParam;
  EXPECT_FALSE(
      current_loop_config_from_bandwidth(T(kR), T(0), T(kLq), T(kLambda), T(kTs), T(2000)).has_value());
  EXPECT_FALSE(
      current_loop_config_from_bandwidth(T(kR), T(kLd), T(kLq), T(kLambda), T(0), T(2000)).has_value());
}

}  // namespace
}  // namespace focrt::foc
