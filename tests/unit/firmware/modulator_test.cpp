#include "focrt/fw/modulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "focrt/foc/svpwm.hpp"

namespace focrt::fw {
namespace {

TEST(Modulator, SameDutiesAsLibraryMinMaxSvpwmInsideTheHexagon) {
  const float vbus = 24.0f;
  for (int k = 0; k < 3600; ++k) {
    const float th = float(k) * 0.01f;
    for (float mag : {0.0f, 1.0f, 7.0f, 13.8f, 13.85f}) {  // up to the inscribed circle Vbus/√3 = 13.856
      const foc::AlphaBeta<float> v{mag * std::cos(th), mag * std::sin(th)};
      const auto ref = foc::svpwm_min_max(v, vbus);
      const auto d = isr_modulate(v, 1.0f / vbus);
      ASSERT_NEAR(d.a, ref.duty.a, 1e-6f);
      ASSERT_NEAR(d.b, ref.duty.b, 1e-6f);
      ASSERT_NEAR(d.c, ref.duty.c, 1e-6f);
    }
  }
}

TEST(Modulator, OutsideTheHexagonScalesOntoItKeepingTheAngleAndDutiesInRange) {
  const float vbus = 24.0f;
  for (int k = 0; k < 360; ++k) {
    const float th = float(k) * 0.0175f;
    const foc::AlphaBeta<float> v{40.0f * std::cos(th), 40.0f * std::sin(th)};
    const auto d = isr_modulate(v, 1.0f / vbus);
    const auto ref = foc::svpwm_min_max(v, vbus);  // the library clamps onto the hexagon radially too
    EXPECT_NEAR(d.a, ref.duty.a, 1e-5f);
    EXPECT_NEAR(d.b, ref.duty.b, 1e-5f);
    for (float x : {d.a, d.b, d.c}) {
      EXPECT_GE(x, 0.0f);
      EXPECT_LE(x, 1.0f);
    }
  }
}

TEST(Modulator, ProducesTheCommandedPhaseVoltages) {
  // Phase voltage to the star point = duty·Vbus − mean; Clarke of it must give back the command.
  const float vbus = 24.0f;
  const foc::AlphaBeta<float> v{5.0f, -3.0f};
  const auto d = isr_modulate(v, 1.0f / vbus);
  const float mean = (d.a + d.b + d.c) / 3.0f * vbus;
  const auto ab = foc::clarke(foc::Abc<float>{d.a * vbus - mean, d.b * vbus - mean, d.c * vbus - mean});
  EXPECT_NEAR(ab.alpha, 5.0f, 1e-4f);
  EXPECT_NEAR(ab.beta, -3.0f, 1e-4f);
}

}  // namespace
}  // namespace focrt::fw
