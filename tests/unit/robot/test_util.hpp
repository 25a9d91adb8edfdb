// Shared helpers of the robot unit tests: shipped deployments and hand-built MotorStates.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"

namespace robot_test {

inline constexpr std::int64_t kMs = 1'000'000;  // one millisecond in nanoseconds

inline focrt::config::Deployment load(const std::string& name) {
  auto d = focrt::config::load_deployment(std::string(FOCRT_CONFIG_DIR) + "/" + name);
  EXPECT_TRUE(d.ok()) << d.error();
  return d.ok() ? *d : focrt::config::Deployment{};
}

// States for the deployment's motors at the given motor-side positions/velocities, fresh, no fault.
inline focrt::interfaces::MotorStates states(const focrt::config::Deployment& d, std::uint64_t seq,
                                             std::int64_t sample_ns, std::initializer_list<double> pos = {},
                                             std::initializer_list<double> vel = {}) {
  focrt::interfaces::MotorStates s;
  s.motor_count = static_cast<std::uint32_t>(d.motors.size());
  s.seq = seq;
  s.sample_time_ns = sample_ns;
  s.publish_time_ns = sample_ns + 100'000;
  for (std::size_t i = 0; i < d.motors.size(); ++i) {
    auto& m = s.motors[i];
    m.id = static_cast<std::uint8_t>(d.motors[i].id);
    m.mode = focrt::interfaces::MotorMode::kPosition;
    m.stale = 0;
    m.position_rad = i < pos.size() ? *(pos.begin() + i) : 0.0;
    m.velocity_rad_s = i < vel.size() ? *(vel.begin() + i) : 0.0;
  }
  return s;
}

}  // namespace robot_test
