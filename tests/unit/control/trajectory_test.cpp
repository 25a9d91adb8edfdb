#include "focrt/control/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {
using focrt::control::TrajectoryLimiter;
using focrt::control::TrajectoryLimits;

struct MoveResult {
  double time_s = 0;
  double max_speed = 0;
  double max_accel = 0;
  double final_pos = 0;
  double final_vel = 0;
  bool complete = false;
};

template <typename T>
MoveResult run(T start, T target, T target_vel, TrajectoryLimits<T> lim, T dt, int max_steps) {
  TrajectoryLimiter<T> tl;
  tl.reset(start, T(0));
  MoveResult r;
  T tgt = target;
  T prev_v = T(0);
  for (int i = 0; i < max_steps; ++i) {
    tgt += target_vel * dt;
    const auto& sp = tl.isr_update(tgt, target_vel, lim, dt);
    r.max_speed = std::fmax(r.max_speed, std::fabs(double(sp.velocity_rev_s)));
    r.max_accel = std::fmax(r.max_accel, std::fabs(double(sp.velocity_rev_s - prev_v) / double(dt)));
    prev_v = sp.velocity_rev_s;
    if (sp.complete && !r.complete) {
      r.complete = true;
      r.time_s = double(i + 1) * double(dt);
      if (target_vel == T(0)) break;
    }
    r.final_pos = double(sp.position_rev);
    r.final_vel = double(sp.velocity_rev_s);
  }
  r.final_pos = double(tl.setpoint().position_rev);
  r.final_vel = double(tl.setpoint().velocity_rev_s);
  return r;
}

TEST(TrajectoryLimiter, TrapezoidalMoveRespectsLimitsAndTakesTheAnalyticTime) {
  // 0 → 1 rev, v_max 2 rev/s, a_max 10 rev/s²: 0.2 s ramps (0.2 rev each) + 0.3 s cruise = 0.7 s.
  const double dt = 1.0 / 40000.0;
  MoveResult r = run<double>(0.0, 1.0, 0.0, {2.0, 10.0}, dt, 80000);
  ASSERT_TRUE(r.complete);
  EXPECT_NEAR(r.time_s, 0.7, 0.007);
  EXPECT_LE(r.max_speed, 2.0 + 1e-9);
  EXPECT_LE(r.max_accel, 10.0 * (1 + 1e-6));
  EXPECT_NEAR(r.final_pos, 1.0, 1e-9);
  EXPECT_NEAR(r.final_vel, 0.0, 1e-9);
}

// Once on a target at rest the setpoint stays exactly there (no drift, no acceleration, complete), and a
// new target sets it moving again within the acceleration limit.
TEST(TrajectoryLimiter, HoldsExactlyOnATargetAtRestAndLeavesItForANewOne) {
  TrajectoryLimiter<float> tl;
  const TrajectoryLimits<float> lim{3.0f, 30.0f};
  const float dt = 25e-6f;
  tl.reset(0.0f, 0.0f);
  int steps = 0;
  while (!tl.setpoint().complete && steps < 100000) {
    tl.isr_update(0.5f, 0.0f, lim, dt);
    ++steps;
  }
  ASSERT_TRUE(tl.setpoint().complete);
  for (int i = 0; i < 1000; ++i) {
    const auto& sp = tl.isr_update(0.5f, 0.0f, lim, dt);
    ASSERT_EQ(sp.position_rev, 0.5f);
    ASSERT_EQ(sp.velocity_rev_s, 0.0f);
    ASSERT_EQ(sp.acceleration_rev_s2, 0.0f);
    ASSERT_TRUE(sp.complete);
  }
  const auto& sp = tl.isr_update(0.0f, 0.0f, lim, dt);
  EXPECT_FALSE(sp.complete);
  EXPECT_LT(sp.velocity_rev_s, 0.0f);
  EXPECT_LE(std::fabs(sp.velocity_rev_s), 30.0f * dt * 1.0001f);
}

TEST(TrajectoryLimiter, TriangularMoveWhenCruiseSpeedIsNotReached) {
  // 0 → 0.1 rev at a_max 10: t = 2·sqrt(d/a) = 0.2 s, peak speed sqrt(a·d) = 1 rev/s.
  const float dt = 1.0f / 40000.0f;
  MoveResult r = run<float>(0.0f, 0.1f, 0.0f, {100.0f, 10.0f}, dt, 40000);
  ASSERT_TRUE(r.complete);
  EXPECT_NEAR(r.time_s, 0.2, 0.004);
  EXPECT_NEAR(r.max_speed, 1.0, 0.01);
  EXPECT_LE(r.max_accel, 10.0 * 1.001);
  EXPECT_NEAR(r.final_pos, 0.1, 1e-6);
}

TEST(TrajectoryLimiter, CatchesAMovingTargetAndArrivesWithItsVelocity) {
  const double dt = 1.0 / 40000.0;
  MoveResult r = run<double>(0.0, 0.5, 1.0, {3.0, 20.0}, dt, 80000);  // 2 s
  ASSERT_TRUE(r.complete);
  EXPECT_NEAR(r.final_vel, 1.0, 1e-9);
  EXPECT_NEAR(r.final_pos, 0.5 + 1.0 * 2.0, 1e-6);
  EXPECT_LE(r.max_speed, 3.0 + 1e-9);
  EXPECT_LE(r.max_accel, 20.0 * (1 + 1e-6));
}

TEST(TrajectoryLimiter, NanPositionRampsVelocityAtTheAccelerationLimit) {
  TrajectoryLimiter<float> tl;
  tl.reset(0.25f, 0.0f);
  const float dt = 1.0f / 40000.0f;
  int steps = 0;
  while (!tl.isr_update(NAN, 5.0f, {10.0f, 50.0f}, dt).complete && steps < 100000) ++steps;
  // 5 rev/s at 50 rev/s² takes 0.1 s = 4000 steps; position advanced by v²/(2a) = 0.25 rev.
  EXPECT_NEAR(steps + 1, 4000, 2);
  EXPECT_NEAR(tl.setpoint().position_rev, 0.5f, 1e-3f);
  EXPECT_FLOAT_EQ(tl.setpoint().velocity_rev_s, 5.0f);
}

TEST(TrajectoryLimiter, InfiniteLimitsJumpStraightToTheCommand) {
  TrajectoryLimiter<float> tl;
  tl.reset(0.0f, 0.0f);
  const auto& sp = tl.isr_update(3.0f, 0.5f, {}, 1e-4f);
  EXPECT_FLOAT_EQ(sp.position_rev, 3.0f);
  EXPECT_FLOAT_EQ(sp.velocity_rev_s, 0.5f);
  EXPECT_TRUE(sp.complete);
}

TEST(TrajectoryLimiter, ReversingTargetMidMoveNeverExceedsTheAccelerationLimit) {
  TrajectoryLimiter<double> tl;
  tl.reset(0.0, 0.0);
  const double dt = 1.0 / 40000.0;
  TrajectoryLimits<double> lim{2.0, 10.0};
  double prev_v = 0, max_a = 0;
  for (int i = 0; i < 60000; ++i) {
    const double tgt = i < 8000 ? 1.0 : -1.0;
    const auto& sp = tl.isr_update(tgt, 0.0, lim, dt);
    max_a = std::fmax(max_a, std::fabs(sp.velocity_rev_s - prev_v) / dt);
    prev_v = sp.velocity_rev_s;
  }
  EXPECT_LE(max_a, 10.0 * (1 + 1e-6));
  EXPECT_NEAR(tl.setpoint().position_rev, -1.0, 1e-9);
  EXPECT_TRUE(tl.setpoint().complete);
}

}  // namespace

namespace {
using focrt::control::TrajectoryLimiter;

TEST(TrajectoryLimiter, FloatSetpointKeepsMovingSlowlyFarFromZero) {
  // At 300 rev a float step is 3e-5 rev; 0.02 rev/s at 40 kHz adds 5e-7 rev per step.
  TrajectoryLimiter<float> tl;
  tl.reset(300.0f, 0.02f);
  for (int i = 0; i < 40000; ++i) tl.isr_update(NAN, 0.02f, {10.0f, 100.0f}, 1.0f / 40000.0f);
  EXPECT_NEAR(tl.setpoint().position_rev, 300.02f, 1e-4f);
}

TEST(TrajectoryLimiter, FloatSetpointReachesADistantTargetExactly) {
  TrajectoryLimiter<float> tl;
  tl.reset(1000.0f, 0.0f);
  for (int i = 0; i < 80000; ++i) tl.isr_update(1000.5f, 0.0f, {2.0f, 10.0f}, 1.0f / 40000.0f);
  EXPECT_FLOAT_EQ(tl.setpoint().position_rev, 1000.5f);
  EXPECT_TRUE(tl.setpoint().complete);
}

}  // namespace
