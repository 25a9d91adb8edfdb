#include "focrt/foc/foc_step.hpp"

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

template <typename T>
class FocStepTest : public ::testing::Test {};
TYPED_TEST_SUITE(FocStepTest, test::Scalars);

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

}  // namespace
}  // namespace focrt::foc
