// Sensor models: quantisation, saturation, noise statistics, encoder geometry and faults.
#include "focrt/motor/sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fm = focrt::motor;

namespace {
constexpr double kPi = std::numbers::pi;
}

TEST(GaussianNoise, HasZeroMeanUnitVarianceAndNormalTails) {
  fm::GaussianNoise<double> g(12345);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  int within1 = 0, beyond3 = 0;
  for (int k = 0; k < n; ++k) {
    const double x = g.next();
    sum += x;
    sum2 += x * x;
    within1 += std::fabs(x) < 1.0 ? 1 : 0;
    beyond3 += std::fabs(x) > 3.0 ? 1 : 0;
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 0.015);
  EXPECT_NEAR(static_cast<double>(within1) / n, std::erf(1.0 / std::sqrt(2.0)), 0.005);
  EXPECT_NEAR(static_cast<double>(beyond3) / n, std::erfc(3.0 / std::sqrt(2.0)), 0.001);
}

TEST(GaussianNoise, SameSeedGivesSameSequenceAndOtherSeedDiffers) {
  fm::GaussianNoise<double> a(99), b(99), c(100);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
}

TEST(CurrentAdc, QuantisationErrorIsAtMostHalfAnLsbOfTheFullScaleRange) {
  fm::CurrentAdcParams<double> p;
  p.full_scale_A = 50.0;
  fm::CurrentAdc<double> adc(p);
  const double lsb = 100.0 / 4096.0;
  EXPECT_DOUBLE_EQ(adc.amps_per_count(), lsb);
  double worst = 0.0;
  for (double i = -49.9; i < 49.9; i += 0.0137) {
    const auto s = adc.sample({i, -i, 0.0});
    worst = std::max(worst, std::fabs(s.current_A.a - i));
    worst = std::max(worst, std::fabs(s.current_A.b + i));
    EXPECT_FALSE(s.saturated[0]);
  }
  EXPECT_LE(worst, 0.5 * lsb + 1e-12);
  EXPECT_GT(worst, 0.45 * lsb);  // and the steps are really there
  EXPECT_EQ(adc.sample({0.0, 0.0, 0.0}).counts[0], 2048);
}

TEST(CurrentAdc, SaturatesAtFullScale) {
  fm::CurrentAdcParams<double> p;
  p.full_scale_A = 50.0;
  fm::CurrentAdc<double> adc(p);
  const auto s = adc.sample({80.0, -80.0, 10.0});
  EXPECT_EQ(s.counts[0], 4095);
  EXPECT_EQ(s.counts[1], 0);
  EXPECT_TRUE(s.saturated[0]);
  EXPECT_TRUE(s.saturated[1]);
  EXPECT_FALSE(s.saturated[2]);
  EXPECT_NEAR(s.current_A.a, 50.0 - 100.0 / 4096.0, 1e-12);
  EXPECT_NEAR(s.current_A.b, -50.0, 1e-12);
}

TEST(CurrentAdc, AppliesOffsetGainAndNoiseOfTheRequestedRms) {
  fm::CurrentAdcParams<double> p;
  p.full_scale_A = 50.0;
  p.offset_A = {0.3, -0.2, 0.0};
  p.gain = {1.02, 0.97, 1.0};
  p.noise_rms_A = 0.1;
  fm::CurrentAdc<double> adc(p);
  const int n = 50000;
  double sa = 0.0, sa2 = 0.0, sb = 0.0;
  for (int k = 0; k < n; ++k) {
    const auto s = adc.sample({10.0, 10.0, 0.0});
    sa += s.current_A.a;
    sa2 += s.current_A.a * s.current_A.a;
    sb += s.current_A.b;
  }
  const double mean_a = sa / n;
  const double rms_a = std::sqrt(sa2 / n - mean_a * mean_a);
  EXPECT_NEAR(mean_a, 10.2 + 0.3, 0.005);
  EXPECT_NEAR(sb / n, 9.7 - 0.2, 0.005);
  // Quantisation adds lsb^2/12 of variance to the Gaussian noise.
  const double lsb = 100.0 / 4096.0;
  EXPECT_NEAR(rms_a, std::sqrt(0.01 + lsb * lsb / 12.0), 0.003);
}

TEST(CurrentAdc, TwoPhaseConfigurationConvertsOnlyAAndB) {
  fm::CurrentAdcParams<double> p;
  p.phases = 2;
  fm::CurrentAdc<double> adc(p);
  const auto s = adc.sample({5.0, -2.0, -3.0});
  EXPECT_EQ(s.phases, 2);
  EXPECT_EQ(s.counts[2], adc.zero_count());
  EXPECT_EQ(s.current_A.c, 0.0);
  EXPECT_NEAR(s.current_A.a, 5.0, adc.amps_per_count());
}

TEST(Encoder, CountsOffsetAndDirectionFollowTheRotor) {
  fm::EncoderParams<double> p;
  p.counts_per_rev = 4096;
  p.offset_mech_rad = 0.25 * 2.0 * kPi;  // a quarter turn
  fm::Encoder<double> enc(p);
  const auto s = enc.sample({0.0, 0.0, 0.0, 0.5 * kPi / 2.0, 0});  // 1/8 turn
  EXPECT_EQ(s.count, 4096u * 3u / 8u);
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.angle_mech_rad, 0.375 * 2.0 * kPi, 1e-12);
  // Three turns on, the multi-turn count has moved by exactly 3 * cpr.
  const auto s3 = enc.sample({0.0, 0.0, 0.0, 0.5 * kPi / 2.0, 3});
  EXPECT_EQ(s3.total_count - s.total_count, 3 * 4096);
  EXPECT_EQ(s3.count, s.count);

  p.direction = -1;
  p.offset_mech_rad = 0.0;
  fm::Encoder<double> rev(p);
  const auto r = rev.sample({0.0, 0.0, 0.0, 0.5 * kPi / 2.0, 0});
  EXPECT_EQ(r.count, 4096u * 7u / 8u);
  EXPECT_EQ(r.total_count, -4096 / 8);
}

TEST(Encoder, ResolutionIsOneCount) {
  fm::EncoderParams<double> p;
  p.counts_per_rev = 16384;
  fm::Encoder<double> enc(p);
  double worst = 0.0;
  for (double th = 0.0; th < 2.0 * kPi; th += 0.001) {
    const auto s = enc.sample({0.0, 0.0, 0.0, th, 0});
    const double err = th - s.angle_mech_rad;
    EXPECT_GE(err, 0.0);
    worst = std::max(worst, err);
  }
  EXPECT_LT(worst, 2.0 * kPi / 16384.0);
}

TEST(Encoder, FaultHooksFreezeLoseAndJump) {
  fm::EncoderParams<double> p;
  p.counts_per_rev = 1000;
  fm::Encoder<double> enc(p);
  const auto a = enc.sample({0.0, 0.0, 0.0, 1.0, 0});
  enc.freeze(true);
  const auto frozen = enc.sample({0.0, 0.0, 0.0, 2.0, 0});
  EXPECT_EQ(frozen.count, a.count);
  EXPECT_TRUE(frozen.valid);
  enc.freeze(false);
  enc.lose_signal(true);
  EXPECT_FALSE(enc.sample({0.0, 0.0, 0.0, 2.0, 0}).valid);
  enc.lose_signal(false);
  enc.jump(250);
  const auto j = enc.sample({0.0, 0.0, 0.0, 1.0, 0});
  EXPECT_EQ(j.total_count, a.total_count + 250);
  enc.clear_faults();
  EXPECT_EQ(enc.sample({0.0, 0.0, 0.0, 1.0, 0}).total_count, a.total_count);
}

TEST(BusVoltageSensor, QuantisesOverItsUnipolarRange) {
  fm::BusVoltageSensorParams<double> p;
  p.full_scale_V = 60.0;
  fm::BusVoltageSensor<double> s(p);
  const double lsb = 60.0 / 4096.0;
  for (double v = 0.0; v < 59.9; v += 0.37) EXPECT_NEAR(s.sample(v).voltage_V, v, 0.5 * lsb + 1e-12);
  EXPECT_TRUE(s.sample(70.0).saturated);
}

TEST(TemperatureSensor, ReadsWithOffsetAndResolution) {
  fm::TemperatureSensorParams<double> p;
  p.offset_C = 1.5;
  p.resolution_C = 0.5;
  fm::TemperatureSensor<double> s(p);
  EXPECT_DOUBLE_EQ(s.sample(40.1), 41.5);
  EXPECT_DOUBLE_EQ(s.sample(40.3), 42.0);
}
