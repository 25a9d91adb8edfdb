#include "focrt/foc/foc_step.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

FOCRT_FOC_SCALAR_TEST_SUITE(FocStepTest);

constexpr double kTs = 25e-6, kVbus = 24.0;

template <typename T>
CurrentLoop<T> make_loop() {
  return CurrentLoop<T>(
      *current_loop_config_from_bandwidth(T(0.1), T(30e-6), T(30e-6), T(0.004), T(kTs), T(2000)));
}

// Balanced phase currents of peak I at angle theta + phi give measured dq (I cos phi, I sin phi).
TYPED_TEST(FocStepTest, MeasuredDqComesFromTwoPhaseCurrents) {
  using T = TypeParam;
  CurrentLoop<T> loop = make_loop<T>();
  const double theta = 1.1, phi = 0.3, amp = 6.0;
  const auto s = test::balanced<T>(amp, theta + phi);
  const auto out = isr_foc_step(loop, FocStepInput<T>{s.a, s.b, T(theta), T(0), T(kVbus), Dq<T>{}});
  EXPECT_NEAR(double(out.i_meas_A.d), amp * std::cos(phi), 1e-4);
  EXPECT_NEAR(double(out.i_meas_A.q), amp * std::sin(phi), 1e-4);
}

// The duties produce (phase-to-star, computed here) the loop's dq voltage rotated by the compensated
// angle theta + 1.5 w Ts.
TYPED_TEST(FocStepTest, DutiesApplyLoopVoltageAtDelayCompensatedAngle) {
  using T = TypeParam;
  CurrentLoop<T> loop = make_loop<T>();
  const double theta = 2.0, w = 3000.0;
  const auto out =
      isr_foc_step(loop, FocStepInput<T>{T(0), T(0), T(theta), T(w), T(kVbus), Dq<T>{T(1), T(5)}});
  ASSERT_FALSE(out.pwm.saturated);
  const double th = theta + 1.5 * w * kTs;
  const double vd = double(out.loop.v_V.d), vq = double(out.loop.v_V.q);
  const test::StarVoltages s = test::star_voltages(out.pwm.duty.a, out.pwm.duty.b, out.pwm.duty.c, kVbus);
  EXPECT_NEAR(s.alpha, vd * std::cos(th) - vq * std::sin(th), 1e-3);
  EXPECT_NEAR(s.beta, vd * std::sin(th) + vq * std::cos(th), 1e-3);
}

// The current loop's voltage limit (Vbus/sqrt(3)) lies inside the hexagon, so whatever the loop asks for,
// SVPWM never has to clamp and the duties stay in [0, 1].
TYPED_TEST(FocStepTest, LoopLimitKeepsSvpwmUnsaturatedForAnyInput) {
  using T = TypeParam;
  CurrentLoop<T> loop = make_loop<T>();
  std::mt19937 rng(51);
  std::uniform_real_distribution<double> cur(-100.0, 100.0), ang(-10.0, 10.0), w(-8000.0, 8000.0);
  for (int i = 0; i < 5000; ++i) {
    const auto out = isr_foc_step(loop, FocStepInput<T>{T(cur(rng)), T(cur(rng)), T(ang(rng)), T(w(rng)),
                                                        T(kVbus), Dq<T>{T(cur(rng)), T(cur(rng))}});
    EXPECT_FALSE(out.pwm.saturated);
    for (const T d : {out.pwm.duty.a, out.pwm.duty.b, out.pwm.duty.c}) {
      EXPECT_GE(d, T(0));
      EXPECT_LE(d, T(1));
    }
  }
}

// The firmware's step (fast_sin_cos, the advance by a short series, duties-only SVPWM) against libm sin/cos
// evaluated at the advanced angle and svpwm_min_max with its sector bookkeeping.
TYPED_TEST(FocStepTest, FastAndLibmTrigGiveTheSameDutiesWithinTrigError) {
  using T = TypeParam;
  CurrentLoop<T> fast_loop = make_loop<T>();
  CurrentLoop<T> std_loop = make_loop<T>();
  const FocStepConfig<T> fast_cfg;
  FocStepConfig<T, SvpwmMinMaxModulator<T>, RecomputeDelay<T>> std_cfg;
  std_cfg.trig = TrigMode::kStd;
  std_cfg.delay.trig = TrigMode::kStd;
  for (int k = 0; k < 1000; ++k) {
    const double theta = 0.0063 * k;
    const auto s = test::balanced<T>(4.0, theta + 1.7);
    // 1000 rad/s: an advance of 0.0375 rad, where the series' error is below 1e-9.
    const FocStepInput<T> in{s.a, s.b, T(theta), T(1000), T(kVbus), Dq<T>{T(0), T(5)}};
    const auto a = isr_foc_step(fast_loop, in, fast_cfg);
    const auto b = isr_foc_step(std_loop, in, std_cfg);
    // 1e-6 trig error on ~10 A and ~10 V signals, amplified by kp and the integrator over the run.
    EXPECT_NEAR(a.pwm.duty.a, b.pwm.duty.a, 1e-4);
    EXPECT_NEAR(a.pwm.duty.b, b.pwm.duty.b, 1e-4);
    EXPECT_NEAR(a.pwm.duty.c, b.pwm.duty.c, 1e-4);
  }
}

// The advance by rotation: within |d|^5/120 of sin/cos of the advanced angle, for advances up to 0.5 rad.
TYPED_TEST(FocStepTest, RotateDelayMatchesTheAdvancedAngleWithinItsSeriesBound) {
  using T = TypeParam;
  for (double theta = -3.0; theta < 3.2; theta += 0.37) {
    for (double delta = -0.5; delta <= 0.5; delta += 0.05) {
      const FocAngle<T> a{T(theta), SinCos<T>{T(std::sin(theta)), T(std::cos(theta))}, T(0)};
      const SinCos<T> r = RotateDelay<T>{}.advance(a, T(delta));
      const double bound = std::pow(std::fabs(delta), 5) / 120.0 + 1e-6;
      EXPECT_NEAR(double(r.sin), std::sin(theta + delta), bound);
      EXPECT_NEAR(double(r.cos), std::cos(theta + delta), bound);
    }
  }
}

// The entry point after Park gives what the whole step gives from the phase currents.
TYPED_TEST(FocStepTest, StepAfterParkEqualsTheWholeStep) {
  using T = TypeParam;
  CurrentLoop<T> whole = make_loop<T>();
  CurrentLoop<T> after_park = make_loop<T>();
  const FocStepConfig<T> cfg;
  for (int k = 0; k < 200; ++k) {
    const double theta = 0.031 * k;
    const auto s = test::balanced<T>(3.0, theta + 0.4);
    const FocStepInput<T> in{s.a, s.b, T(theta), T(2500), T(kVbus), Dq<T>{T(-1), T(6)}};
    const auto a = isr_foc_step(whole, in, cfg);
    const FocAngle<T> angle{in.theta_rad, fast_sin_cos(in.theta_rad), in.omega_rad_s};
    const auto b = isr_foc_current_step(after_park, angle, isr_foc_measure(in.i_a_A, in.i_b_A, angle.sc),
                                        in.i_ref_A, in.vbus_V, cfg);
    ASSERT_EQ(a.pwm.duty.a, b.pwm.duty.a);
    ASSERT_EQ(a.pwm.duty.b, b.pwm.duty.b);
    ASSERT_EQ(a.pwm.duty.c, b.pwm.duty.c);
    ASSERT_EQ(a.loop.v_V.d, b.loop.v_V.d);
  }
}

}  // namespace
}  // namespace focrt::foc
