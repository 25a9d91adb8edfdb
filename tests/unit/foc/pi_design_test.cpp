#include "focrt/foc/pi_design.hpp"

#include <complex>

#include "foc_test_util.hpp"
#include "focrt/foc/pi.hpp"

namespace focrt::foc {
namespace {

FOCRT_FOC_SCALAR_TEST_SUITE(PiDesignTest);

constexpr double kR = 0.1, kL = 30e-6, kF = 2000.0;

// Continuous closed loop C(s) P(s) / (1 + C(s) P(s)), P = 1/(R + sL), C = kp + ki/s, written out here.
double continuous_closed_loop_gain(double kp, double ki, double f) {
  const std::complex<double> s(0.0, 2.0 * test::kPiD * f);
  const std::complex<double> open = (kp + ki / s) / (kR + s * kL);
  return std::abs(open / (1.0 + open));
}

TYPED_TEST(PiDesignTest, BandwidthGainsGiveMinus3dBAtDesignFrequencyOnRlPlant) {
  using T = TypeParam;
  const auto g = current_pi_gains_from_bandwidth(T(kL), T(kR), T(kF));
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(continuous_closed_loop_gain(g->kp, g->ki, kF), 1.0 / std::sqrt(2.0), 1e-5);
  // Pole-zero cancellation: the closed loop is exactly first order, |T| = 1/sqrt(1 + (f/fc)^2).
  for (const double f : {100.0, 1000.0, 5000.0, 20000.0}) {
    EXPECT_NEAR(continuous_closed_loop_gain(g->kp, g->ki, f), 1.0 / std::sqrt(1.0 + (f / kF) * (f / kF)),
                1e-5);
  }
  EXPECT_NEAR(current_loop_bandwidth_Hz(g->kp, T(kL)), T(kF), T(kF) * T(1e-5));
}

TYPED_TEST(PiDesignTest, SeedHalfTauGainsGiveHalfTheBandwidth) {
  using T = TypeParam;
  const auto g = current_pi_gains_seed_half_tau(T(kL), T(kR), T(kF));
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(continuous_closed_loop_gain(g->kp, g->ki, kF / 2.0), 1.0 / std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(continuous_closed_loop_gain(g->kp, g->ki, kF), 1.0 / std::sqrt(5.0), 1e-5);
}

TYPED_TEST(PiDesignTest, InvalidPlantGivesNoGains) {
  using T = TypeParam;
  EXPECT_FALSE(current_pi_gains_from_bandwidth(T(0), T(kR), T(kF)).has_value());
  EXPECT_FALSE(current_pi_gains_from_bandwidth(T(kL), T(-1), T(kF)).has_value());
  EXPECT_FALSE(
      current_pi_gains_from_bandwidth(T(kL), T(kR), std::numeric_limits<T>::quiet_NaN()).has_value());
  EXPECT_FALSE(speed_pi_gains_from_bandwidth(T(1e-5), T(0), T(20)).has_value());
}

// The sampled current loop: our Pi (no anti-windup) driving an exactly discretised RL plant through a
// chosen delay of whole periods (0..3). Written from the plant's ODE, independent of
// sampled_current_loop_gain().
template <typename T>
class SampledLoop {
 public:
  SampledLoop(const PiGains<T>& g, double ts, int delay)
      : pi_(config(g, ts)), a_(std::exp(-kR * ts / kL)), b_((1.0 - a_) / kR), delay_(delay) {}

  // One period with reference `ref`; returns the plant current after it.
  double step(double ref) {
    const double u = static_cast<double>(pi_.isr_update(T(ref - i_)));
    for (int k = 3; k > 0; --k) v_hist_[k] = v_hist_[k - 1];
    v_hist_[0] = u;
    i_ = a_ * i_ + b_ * v_hist_[delay_];
    return i_;
  }

 private:
  static PiConfig<T> config(const PiGains<T>& g, double ts) {
    PiConfig<T> c;
    c.kp = g.kp;
    c.ki = g.ki;
    c.ts_s = T(ts);
    c.anti_windup = AntiWindup::kNone;
    return c;
  }
  Pi<T> pi_;
  double a_, b_;
  int delay_;
  double i_ = 0.0, v_hist_[4] = {0, 0, 0, 0};
};

// The steady amplitude ratio of the sampled loop for a sinusoidal reference at f.
template <typename T>
double simulated_gain_at(const PiGains<T>& g, double ts, int delay, double f) {
  SampledLoop<T> loop(g, ts, delay);
  double peak = 0.0;
  const int n_period = static_cast<int>(std::lround(1.0 / (f * ts)));
  for (int n = 0; n < 40 * n_period; ++n) {
    const double i = loop.step(std::sin(2.0 * test::kPiD * f * n * ts));
    if (n >= 30 * n_period) peak = std::max(peak, std::abs(i));
  }
  return peak;
}

TYPED_TEST(PiDesignTest, SampledGainModelMatchesSimulatedLoop) {
  using T = TypeParam;
  const double ts = 1.0 / 40000.0;
  const auto g = current_pi_gains_from_bandwidth(T(kL), T(kR), T(kF));
  for (const int delay : {0, 1}) {
    // 40 kHz / 2 kHz = 20 samples per period: the sampled peak undershoots the true peak by at most
    // 1 - cos(pi/20) = 1.2 %.
    const double model = sampled_current_loop_gain(double(g->kp), double(g->ki), kL, kR, ts, delay, kF);
    EXPECT_NEAR(simulated_gain_at<T>(*g, ts, delay, kF), model, 0.015 * model) << delay;
  }
}

TYPED_TEST(PiDesignTest, SampledDesignPutsMinus3dBAtDesignFrequency) {
  using T = TypeParam;
  for (const double fs : {20000.0, 30000.0, 40000.0}) {
    for (const int delay : {0, 1}) {
      const auto g = current_pi_gains_for_sampled_bandwidth(T(kL), T(kR), T(kF), T(1.0 / fs), delay);
      ASSERT_TRUE(g.has_value());
      EXPECT_NEAR(simulated_gain_at<T>(*g, 1.0 / fs, delay, kF), 1.0 / std::sqrt(2.0), 0.02)
          << fs << " " << delay;
      EXPECT_NEAR(double(g->ki / g->kp), kR / kL, 1e-3 * kR / kL);  // zero still cancels the plant pole
    }
  }
}

// What the delay does to the continuous design kp = 2 pi f L at 40 kHz (documented in
// docs/seed-discrepancies.md): -3 dB moves to about 1.26 f with no delay and 2.4 f with one period.
TYPED_TEST(PiDesignTest, ContinuousDesignOnSampledLoopOvershootsBandwidth) {
  using T = TypeParam;
  const double ts = 1.0 / 40000.0;
  const auto g = current_pi_gains_from_bandwidth(T(kL), T(kR), T(kF));
  auto bw = [&](int delay) {
    double f = 100.0;
    while (sampled_current_loop_gain(double(g->kp), double(g->ki), kL, kR, ts, delay, f) >=
           1.0 / std::sqrt(2.0)) {
      f *= 1.001;
    }
    return f;
  };
  EXPECT_NEAR(bw(0) / kF, 1.26, 0.03);
  EXPECT_NEAR(bw(1) / kF, 2.40, 0.05);
}

// The overshoot of the sampled loop's response to a unit step.
template <typename T>
double step_overshoot(const PiGains<T>& g, double ts, int delay) {
  SampledLoop<T> loop(g, ts, delay);
  double peak = 0.0;
  for (int n = 0; n < 4000; ++n) peak = std::max(peak, loop.step(1.0));
  return peak - 1.0;
}

// With one period of delay the continuous design rings: ~2.5 % overshoot at 40 kHz, ~17 % at 30 kHz
// (f = 2 kHz); the sampled design, with lower kp, does not overshoot measurably.
TYPED_TEST(PiDesignTest, DelayMakesContinuousDesignOvershootButNotSampledDesign) {
  using T = TypeParam;
  const auto continuous = *current_pi_gains_from_bandwidth(T(kL), T(kR), T(kF));
  const double os40 = step_overshoot<T>(continuous, 1.0 / 40000.0, 1);
  EXPECT_GT(os40, 0.015);
  EXPECT_LT(os40, 0.035);
  EXPECT_GT(step_overshoot<T>(continuous, 1.0 / 30000.0, 1), 0.10);
  for (const double fs : {30000.0, 40000.0}) {
    const auto sampled = *current_pi_gains_for_sampled_bandwidth(T(kL), T(kR), T(kF), T(1.0 / fs), 1);
    EXPECT_LT(step_overshoot<T>(sampled, 1.0 / fs, 1), 0.005) << fs;
  }
}

// Rigid body omega/iq = Kt/(J s): the proportional part crosses over at the design frequency.
TYPED_TEST(PiDesignTest, SpeedGainsCrossOverAtDesignFrequency) {
  using T = TypeParam;
  const double j = 2e-5, kt = 0.06, f = 50.0;
  const auto g = speed_pi_gains_from_bandwidth(T(j), T(kt), T(f));
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(double(g->kp) * kt / (j * 2.0 * test::kPiD * f), 1.0, 1e-5);
  EXPECT_NEAR(double(g->ki / g->kp), 2.0 * test::kPiD * f / 4.0, 1e-3);
}

// Time at which a first-order response, simulated here with a fine explicit Euler step, first reaches
// 1 - 1/e of its final value: that is the system's time constant.
template <typename Derivative>
double simulated_time_constant_s(Derivative derivative, double final_value, double dt_s) {
  double x = 0.0;
  double t = 0.0;
  while (x < (1.0 - std::exp(-1.0)) * final_value && t < 10.0) {
    x += derivative(x) * dt_s;
    t += dt_s;
  }
  return t;
}

TEST(PiDesignRules, ElectricalTimeConstantIsTheRlStepsTimeConstant) {
  const double r = 0.12, l = 45e-6, v = 1.2;
  const double simulated = simulated_time_constant_s([&](double i) { return (v - r * i) / l; }, v / r, 1e-8);
  EXPECT_NEAR(electrical_time_constant_s(l, r), simulated, 1e-3 * simulated);
  EXPECT_EQ(electrical_time_constant_s(l, 0.0), 0.0);
}

TEST(PiDesignRules, SpeedLoopTimeConstantIsTheProportionalSpeedLoopsTimeConstant) {
  // J dw/dt = Kt * kp * (w_ref - w): a first-order lag with tau = J / (Kt kp).
  const double j = 2e-5, kt = 0.08, kp = 0.05, w_ref = 100.0;
  const double simulated =
      simulated_time_constant_s([&](double w) { return kt * kp * (w_ref - w) / j; }, w_ref, 1e-6);
  EXPECT_NEAR(speed_loop_time_constant_s(j, kp, kt), simulated, 1e-3 * simulated);
}

TEST(PiDesignRules, RuleOfThumbBandwidthIsATenthOfTheSwitchingFrequency) {
  // The seed's own example: 20 kHz switching gives about 2 kHz of current-loop bandwidth.
  EXPECT_DOUBLE_EQ(current_bandwidth_rule_of_thumb_Hz(20000.0), 2000.0);
  EXPECT_FLOAT_EQ(current_bandwidth_rule_of_thumb_Hz(40000.0f), 4000.0f);
}

}  // namespace
}  // namespace focrt::foc
