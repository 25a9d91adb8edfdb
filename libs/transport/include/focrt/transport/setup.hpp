// Configure-time helpers of focrt-can-transport: the motor table and options from a deployment, and the
// buses the deployment names (SimBus segments created by focrt-motor-sim, or SocketCAN interfaces). Not RT:
// these allocate, open files and may wait.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "focrt/can/bus.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/rt/status.hpp"
#include "focrt/transport/cycle.hpp"

namespace focrt::transport {

struct TransportSetup {
  std::vector<TransportMotor> motors;  // in deployment order (MotorStates.motors[] follows it)
  TransportOptions options;
  // The first motor range the compact wire format cannot carry (compact_wire_range_problem); empty when it
  // carries them all. focrt-can-transport refuses to run compact then.
  std::string compact_range_problem;
};

// The first range of motor `m` that the compact wire format (int16 position, velocity and torque at the
// rotor) cannot carry, as text naming the key, the joint value, the rotor value and the int16 range; empty
// when it carries them all. Joint limits go through the gear: a 6:1 joint at 20 rad/s turns its rotor at
// 19.1 rev/s, beyond the int16 velocity register's 8.19 rev/s, and a reading there would saturate.
[[nodiscard]] std::string compact_wire_range_problem(const config::MotorConfig& m);

// Motors with their bus index (deployment bus order) and mapping; the period from the process table with
// the deployment's override for focrt-can-transport; the compact wire format, and whether a motor's limits
// need more range than it has at that motor's gear ratio (the supervisor must be able to see a joint reach
// its limits, so such a deployment does not run on the compact format).
[[nodiscard]] rt::Result<TransportSetup> transport_setup_from(const config::Deployment& d);

struct OpenedBuses {
  std::vector<std::unique_ptr<can::Bus>> buses;  // deployment bus order
  [[nodiscard]] std::vector<can::Bus*> pointers() const;
};

// Opens every bus of the deployment. A simulated bus is waited for up to `wait_for_sim` (focrt-motor-sim
// creates it and may still be starting).
[[nodiscard]] rt::Result<OpenedBuses> open_buses(const config::Deployment& d,
                                                 std::chrono::milliseconds wait_for_sim);

}  // namespace focrt::transport
