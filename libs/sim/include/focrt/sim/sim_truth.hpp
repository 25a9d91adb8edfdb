// SimTruth: what the simulated hardware really did, published by focrt-motor-sim once per 1 ms chunk on
// {"focrt", <robot>, "SimTruth"}: each joint's true angle and speed (from the plant / leg integrator, not
// the encoders) and, for the leg, the true foot position — the ground truth for tracking-error figures.
// Plain, trivially copyable, versioned, fixed capacity like interfaces/messages.hpp; only the simulator
// publishes it and nothing on the control path may read it (a controller that used it would be cheating).
#pragma once

#include <array>
#include <cstdint>

#include "focrt/interfaces/messages.hpp"

namespace focrt::sim {

struct SimJointTruth {
  std::uint8_t id = 0;
  std::uint8_t reserved[7] = {};
  // The mechanical joint: for the leg, the leg integrator's own angle and speed (whatever direction and
  // gear the deployment declares); for the other loads, the rotor's through rotor = direction · gear · joint.
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
};

struct SimTruth {
  static constexpr std::uint32_t kObserverRingSlots = 256;  // observers read it (ipc/observer_ring.hpp)
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint32_t motor_count = 0;
  std::uint64_t seq = 0;             // chunk number
  std::int64_t sim_time_ns = 0;      // simulated time at the end of the chunk
  std::int64_t publish_time_ns = 0;  // CLOCK_MONOTONIC
  std::uint8_t foot_valid = 0;       // 1 for the leg load
  std::uint8_t reserved[7] = {};
  double foot_x_m = 0.0;  // hip frame, x forward
  double foot_z_m = 0.0;  // hip frame, z up
  std::array<SimJointTruth, interfaces::kMaxMotors> joints{};
};

static_assert(interfaces::kIsShmMessage<SimTruth> && sizeof(SimTruth) == 56 + 16 * 24);

}  // namespace focrt::sim

template <>
struct focrt::interfaces::TopicName<focrt::sim::SimTruth> {
  static constexpr const char* kValue = "SimTruth";
};
