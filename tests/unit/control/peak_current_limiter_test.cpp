#include "focrt/control/peak_current_limiter.hpp"

#include <gtest/gtest.h>

namespace {
using namespace focrt::control;

TEST(PeakCurrentLimiter, AllowsPeakForTheConfiguredTimeThenFallsToContinuous) {
  PeakCurrentLimiter<double> lim;
  PeakCurrentConfig<double> c{11.0, 15.0, 5.0};
  double t = 0, dt = 1e-3, limit = lim.update(c, 0.0, dt);
  EXPECT_DOUBLE_EQ(limit, 15.0);
  // Hold the peak: the limit stays at peak for 90 % of t_peak (then tapers), and is continuous after t_peak.
  while (t < 4.4) {
    limit = lim.update(c, 15.0, dt);
    t += dt;
  }
  EXPECT_DOUBLE_EQ(limit, 15.0);
  while (t < 5.05) {
    limit = lim.update(c, 15.0, dt);
    t += dt;
  }
  EXPECT_DOUBLE_EQ(limit, 11.0);
}

TEST(PeakCurrentLimiter, BudgetRefillsBelowContinuousCurrent) {
  PeakCurrentLimiter<float> lim;
  PeakCurrentConfig<float> c{10.0f, 20.0f, 1.0f};
  for (int i = 0; i < 2000; ++i) lim.update(c, 20.0f, 1e-3f);
  EXPECT_FLOAT_EQ(lim.limit_A(), 10.0f);
  // Capacity (400 − 100)·1 = 300 A²s refills at 100 A²/s at zero current: 3 s.
  for (int i = 0; i < 3100; ++i) lim.update(c, 0.0f, 1e-3f);
  EXPECT_FLOAT_EQ(lim.limit_A(), 20.0f);
}

}  // namespace
