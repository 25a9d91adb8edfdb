// focrt-impedance's ports ({"focrt", robot, ...}): what it subscribes to and publishes, with queue
// depths. main.cpp creates its ports from these declarations; the tests take topics and types from them;
// tests/unit/ipc/port_graph_test.cpp checks them against the other processes and docs/host-stack.md.
#pragma once

#include <array>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/ports.hpp"

namespace focrt::impedance_ports {

inline constexpr const char* kProcess = "focrt-impedance";

using ipc::PortCondition;

// The loop wakes on the transport's states: always the newest.
inline constexpr ipc::SubscriberPort<interfaces::MotorStates> kMotorStates{.queue_capacity = 1,
                                                                           .wakes = true};
// The supervisor's clamped copy of the DDS setpoints (never the raw topic): the newest, read once per
// MotorStates cycle, not waited on.
inline constexpr ipc::SubscriberPort<interfaces::JointSetpoints> kVettedSetpoints{
    .suffix = interfaces::kVettedSetpointsSuffix,
    .queue_capacity = 1,
    .when = PortCondition::kSetpointsEnabled};

// One per MotorStates sample, for the supervisor to vet.
inline constexpr ipc::PublisherPort<interfaces::JointCommands> kJointCommands{};
// One per sample; unhealthy on SIGTERM so the supervisor knows at once that no more commands come.
inline constexpr ipc::PublisherPort<interfaces::ControllerHeartbeat> kControllerHeartbeat{};
// 10 Hz loop health.
inline constexpr ipc::PublisherPort<interfaces::LoopStats> kLoopStats{.suffix = kProcess,
                                                                      .history_capacity = 1};

inline constexpr std::array kPorts{ipc::port_info(kMotorStates), ipc::port_info(kVettedSetpoints),
                                   ipc::port_info(kJointCommands), ipc::port_info(kControllerHeartbeat),
                                   ipc::port_info(kLoopStats)};

}  // namespace focrt::impedance_ports
