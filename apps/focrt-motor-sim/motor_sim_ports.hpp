// focrt-motor-sim's ports ({"focrt", robot, ...}; none with --no-ipc): it publishes only, its inputs are
// the simulated CAN buses. main.cpp creates its ports from these declarations; the tests take topics and
// types from them; tests/unit/ipc/port_graph_test.cpp checks them against the other processes and
// docs/host-stack.md.
#pragma once

#include <array>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/sim/sim_truth.hpp"

namespace focrt::motor_sim_ports {

inline constexpr const char* kProcess = "focrt-motor-sim";

// Every 1 ms chunk: the true joint angles and foot position (for tests and tracking figures only; nothing
// on the control path reads it).
inline constexpr ipc::PublisherPort<sim::SimTruth> kSimTruth{.history_capacity = 1};
// 1 Hz loop health.
inline constexpr ipc::PublisherPort<interfaces::LoopStats> kLoopStats{.suffix = kProcess,
                                                                      .history_capacity = 1};

inline constexpr std::array kPorts{ipc::port_info(kSimTruth), ipc::port_info(kLoopStats)};

}  // namespace focrt::motor_sim_ports
