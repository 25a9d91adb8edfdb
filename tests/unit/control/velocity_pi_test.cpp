#include "focrt/control/velocity_pi.hpp"

#include <gtest/gtest.h>

namespace {
using namespace focrt::control;

TEST(VelocityPi, RemovesSteadyStateErrorOnAnIntegratorPlantWithLoad) {
  // Plant: J dω/dt = u − load. With PI the speed settles at the command despite the load.
  VelocityPi<double> pi;
  VelocityPiGains<double> g{0.5, 20.0, 10.0};
  double w = 0, J = 0.01, load = 0.3, dt = 1e-4;
  for (int i = 0; i < 50000; ++i) {
    double u = pi.isr_update(g, 2.0, w, dt);
    w += (u - load) / J * dt;
  }
  EXPECT_NEAR(w, 2.0, 1e-6);
  EXPECT_NEAR(pi.integral(), 0.3, 1e-6);
}

TEST(VelocityPi, IntegratorDoesNotWindUpWhileSaturated) {
  VelocityPi<float> pi;
  VelocityPiGains<float> g{1.0f, 100.0f, 2.0f};
  for (int i = 0; i < 10000; ++i) EXPECT_LE(pi.isr_update(g, 100.0f, 0.0f, 1e-3f), 2.0f);
  EXPECT_LE(pi.integral(), 2.0f);
  // Once the error reverses, the output leaves saturation at once instead of after unwinding.
  EXPECT_LT(pi.isr_update(g, 0.0f, 5.0f, 1e-3f), 0.0f);
}

}  // namespace
