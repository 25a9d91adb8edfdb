// The −3 dB bandwidth of the dq current loop as the ISR runs it, found here by simulating the loop in the
// time domain (a sinusoidal reference, the amplitude of the current it produces), independently of
// foc::sampled_current_loop_gain's z-domain formula and of foc::Pi: the RL plant held constant over each PWM
// period (its exact zero-order-hold solution), a backward-Euler PI written out here, and one period between
// sampling and the voltage taking effect. These are the figures docs/firmware.md, derived.hpp, README.md
// and docs/seed-discrepancies.md quote.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "focrt/fw/config.hpp"
#include "focrt/fw/derived.hpp"

namespace {

struct Loop {
  double kp, ki, resistance_ohm, inductance_H, ts_s;
  int delay_periods;
};

// Amplitude of i / i_ref for a unit sinusoid at f, measured over whole periods after the start-up decays.
double simulated_gain(const Loop& l, double f) {
  const double a = std::exp(-l.resistance_ohm * l.ts_s / l.inductance_H);
  const double b = (1.0 - a) / l.resistance_ohm;
  const int per_period = static_cast<int>(std::lround(1.0 / (f * l.ts_s)));
  const double w_exact = 2.0 * std::numbers::pi / per_period;  // a whole number of samples per period
  const int settle = 60 * per_period, measure = 200 * per_period;
  double i = 0.0, integ = 0.0, pending[4] = {0, 0, 0, 0};
  double s = 0.0, c = 0.0;
  for (int k = 0; k < settle + measure; ++k) {
    const double ref = std::sin(w_exact * k);
    const double e = ref - i;
    integ += l.ki * l.ts_s * e;
    const double v = l.kp * e + integ;
    for (int d = 3; d > 0; --d) pending[d] = pending[d - 1];
    pending[0] = v;
    i = a * i + b * pending[l.delay_periods];
    if (k >= settle) {
      s += i * std::sin(w_exact * k);
      c += i * std::cos(w_exact * k);
    }
  }
  return 2.0 * std::hypot(s, c) / measure;
}

// The lowest frequency where the simulated gain falls below 1/√2 (the loop may peak first).
double simulated_bandwidth_Hz(const Loop& l) {
  const double target = 1.0 / std::sqrt(2.0);
  double lo = 20.0;
  double hi = lo;
  while (simulated_gain(l, hi) >= target) {
    lo = hi;
    hi *= 1.03;
  }
  for (int it = 0; it < 20; ++it) {
    const double mid = 0.5 * (lo + hi);
    (simulated_gain(l, mid) >= target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Loop continuous_design(double r, double l, double f, double fs) {
  return {2.0 * std::numbers::pi * f * l, 2.0 * std::numbers::pi * f * r, r, l, 1.0 / fs, 1};
}

// The firmware's defaults (1 kHz on the 0.06 ohm, 30 uH motor at 40 kHz): kp = 2π·bw·L would measure ≈ 1.4×.
TEST(CurrentGainFigures, ContinuousDesignAtTheFirmwareDefaultsMeasuresAbout1p4TimesTheBandwidth) {
  const focrt::fw::ServoConfig<double> c;
  ASSERT_DOUBLE_EQ(c.current_bw_Hz, 1000.0);
  ASSERT_DOUBLE_EQ(c.pwm_rate_Hz, 40000.0);
  const double bw = simulated_bandwidth_Hz(
      continuous_design(c.motor_resistance_ohm, c.motor_inductance_H, c.current_bw_Hz, c.pwm_rate_Hz));
  EXPECT_NEAR(bw / c.current_bw_Hz, 1.4, 0.03);
}

// docs/seed-discrepancies.md's worked case: 2 kHz on 0.1 ohm, 30 uH at 40 kHz: ≈ 2.4×.
TEST(CurrentGainFigures, ContinuousDesignAt2kHzMeasuresAbout2p4TimesTheBandwidth) {
  const double bw = simulated_bandwidth_Hz(continuous_design(0.1, 30e-6, 2000.0, 40000.0));
  EXPECT_NEAR(bw / 2000.0, 2.4, 0.05);
}

// What the firmware derives instead: the simulated loop's −3 dB point is the configured bandwidth.
TEST(CurrentGainFigures, DerivedGainsPutTheSimulatedBandwidthAtTheConfiguredOne) {
  const focrt::fw::ServoConfig<double> c;
  const auto d = focrt::fw::derive(c);
  ASSERT_TRUE(d.has_value());
  const Loop l{d->current_loop.kp_q, d->current_loop.ki_q, c.motor_resistance_ohm,
               c.motor_inductance_H, 1.0 / c.pwm_rate_Hz,  focrt::fw::kLoopDelayPeriods};
  EXPECT_NEAR(simulated_bandwidth_Hz(l) / c.current_bw_Hz, 1.0, 0.02);
}

}  // namespace
