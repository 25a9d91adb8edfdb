// Seed section 9 cascade (position P + velocity feed-forward -> speed PI -> torque) on a rigid body
// simulated in the test: the following error on a ramp is v/Kp without feed-forward and zero with it.
#include "focrt/control/position_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "focrt/control/velocity_pi.hpp"

namespace focrt::control {
namespace {

struct RampResult {
  double following_error_rev;
};

// Rigid body J dw/dt = tau (rev units: J in N m s^2/rev), torque from the speed PI, ramp reference.
RampResult track_ramp(double kff) {
  const double j = 1e-3;
  const double dt = 1e-4;
  const double ramp_rev_s = 0.5;
  PositionLoopGains<double> pos{20.0, kff, 10.0};
  VelocityPiGains<double> vel{0.2, 4.0, 50.0};
  VelocityPi<double> speed;
  double position = 0.0;
  double velocity = 0.0;
  double error = 0.0;
  for (int n = 0; n < 40000; ++n) {  // 4 s: many position-loop time constants
    const double t = n * dt;
    const double reference = ramp_rev_s * t;
    const double omega_ref = isr_position_loop(pos, reference, ramp_rev_s, position);
    const double torque = speed.isr_update(vel, omega_ref, velocity, dt);
    velocity += torque / j * dt;
    position += velocity * dt;
    error = reference + ramp_rev_s * dt - position;
  }
  return {error};
}

TEST(PositionLoop, RampFollowingErrorIsVelocityOverKpWithoutFeedForward) {
  // With Kff = 0 and an integrating speed loop (zero speed error in steady state), omega = v requires
  // Kp (theta_ref - theta) = v: the following error is v / Kp = 0.5 / 20 = 0.025 rev.
  const RampResult r = track_ramp(0.0);
  EXPECT_NEAR(r.following_error_rev, 0.5 / 20.0, 1e-3);
}

TEST(PositionLoop, FullVelocityFeedForwardRemovesTheRampFollowingError) {
  const RampResult r = track_ramp(1.0);
  EXPECT_NEAR(r.following_error_rev, 0.0, 1e-3);
}

TEST(PositionLoop, VelocitySetpointIsClampedToTheLimit) {
  const PositionLoopGains<float> g{100.0f, 1.0f, 2.0f};
  EXPECT_FLOAT_EQ(isr_position_loop(g, 10.0f, 0.0f, 0.0f), 2.0f);
  EXPECT_FLOAT_EQ(isr_position_loop(g, -10.0f, 0.0f, 0.0f), -2.0f);
  EXPECT_FLOAT_EQ(isr_position_loop(g, 0.01f, 0.5f, 0.0f), 100.0f * 0.01f + 0.5f);
}

}  // namespace
}  // namespace focrt::control
