#include "focrt/control/position_law.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {
using namespace focrt::control;

TEST(PositionLaw, TorqueIsSpringPlusDamperPlusFeedforward) {
  PositionLaw<float> law;
  PositionGains<float> g{20.0f, 0.0f, 0.5f, 0.0f};
  PositionInput<float> in;
  in.position_cmd_rev = 0.1f;
  in.velocity_cmd_rev_s = 1.0f;
  in.feedforward_Nm = 0.3f;
  in.kp_scale = 0.5f;
  in.kd_scale = 2.0f;
  in.position_rev = 0.05f;
  in.velocity_rev_s = 0.2f;
  auto out = law.isr_update(g, in, 1e-4f);
  const float expected = 20.0f * 0.5f * 0.05f + 0.5f * 2.0f * 0.8f + 0.3f;
  EXPECT_NEAR(out.torque_Nm, expected, 1e-5f);
  EXPECT_FALSE(out.limited);
}

TEST(PositionLaw, OutputIsClampedToMaximumTorque) {
  PositionLaw<float> law;
  PositionGains<float> g{100.0f, 0.0f, 0.0f, 0.0f};
  PositionInput<float> in;
  in.position_cmd_rev = 1.0f;
  in.max_torque_Nm = 0.7f;
  auto out = law.isr_update(g, in, 1e-4f);
  EXPECT_FLOAT_EQ(out.torque_Nm, 0.7f);
  EXPECT_TRUE(out.limited);
  in.position_cmd_rev = -1.0f;
  EXPECT_FLOAT_EQ(law.isr_update(g, in, 1e-4f).torque_Nm, -0.7f);
}

TEST(PositionLaw, IntegralGrowsWithErrorAndStopsAtIlimit) {
  PositionLaw<double> law;
  PositionGains<double> g{0.0, 10.0, 0.0, 0.25};
  PositionInput<double> in;
  in.position_cmd_rev = 0.1;
  auto out = law.isr_update(g, in, 0.01);
  EXPECT_NEAR(out.i_term_Nm, 10.0 * 0.1 * 0.01, 1e-12);
  for (int i = 0; i < 10000; ++i) out = law.isr_update(g, in, 0.01);
  EXPECT_DOUBLE_EQ(out.i_term_Nm, 0.25);
}

TEST(PositionLaw, NanInputGivesZeroTorque) {
  PositionLaw<float> law;
  PositionGains<float> g{1.0f, 0.0f, 1.0f, 0.0f};
  PositionInput<float> in;
  in.position_rev = NAN;
  auto out = law.isr_update(g, in, 1e-4f);
  EXPECT_EQ(out.torque_Nm, 0.0f);
}

}  // namespace
