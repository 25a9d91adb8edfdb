#include "focrt/control/encoder_pll.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace {
using focrt::control::EncoderPll;

TEST(EncoderPll, TracksConstantVelocityAcrossManyTurns) {
  EncoderPll<float> pll;
  const uint32_t cpr = 16384;
  const float dt = 1.0f / 40000.0f;
  pll.configure(cpr, 300.0f, dt);
  pll.reset(0);
  const double v = 7.3;  // rev/s
  double pos = 0;
  for (int i = 0; i < 80000; ++i) {  // 2 s, 14.6 turns
    pos += v * double(dt);
    const auto count = uint32_t(std::llround(pos * cpr)) % cpr;
    pll.isr_update(count);
  }
  EXPECT_NEAR(pll.velocity_rev_s(), v, 0.02);
  EXPECT_NEAR(pll.position_rev(), pos, 2.0 / cpr);
  EXPECT_EQ(pll.turns(), int32_t(pos));
}

TEST(EncoderPll, NegativeMotionCountsTurnsDown) {
  EncoderPll<double> pll;
  pll.configure(4096, 200.0, 1e-4);
  pll.reset(100);
  double pos = 100.0 / 4096;
  for (int i = 0; i < 30000; ++i) {
    pos -= 2.0 * 1e-4;
    const double frac = pos - std::floor(pos);
    pll.isr_update(uint32_t(std::llround(frac * 4096)) % 4096);
  }
  EXPECT_NEAR(pll.velocity_rev_s(), -2.0, 0.01);
  EXPECT_NEAR(pll.position_rev(), pos, 2.0 / 4096);
}

TEST(EncoderPll, InnovationReportsAJump) {
  EncoderPll<float> pll;
  pll.configure(16384, 300.0f, 1.0f / 40000.0f);
  pll.reset(1000);
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(pll.isr_update(1000), 0.0f, 1e-6f);
  const float innov = pll.isr_update(1000 + 4096);  // a quarter turn in one 25 µs period
  EXPECT_NEAR(innov, 0.25f, 1e-4f);
}

TEST(EncoderPll, StepResponseSettlesWithoutSteadyStateError) {
  EncoderPll<double> pll;
  pll.configure(1u << 20, 100.0, 1e-4);
  pll.reset(0);
  double out = 0;
  for (int i = 0; i < 2000; ++i) {
    pll.isr_update(1u << 16);
    out = pll.position_rev();
  }
  EXPECT_NEAR(out, double(1u << 16) / double(1u << 20), 1e-9);
  EXPECT_NEAR(pll.velocity_rev_s(), 0.0, 1e-6);
}

}  // namespace
