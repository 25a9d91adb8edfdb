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
};

// Motors with their bus index (deployment bus order) and mapping; the period from the process table with
// the deployment's override for focrt-can-transport.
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
