// focrt-supervisor's ports ({"focrt", robot, ...}): what it subscribes to and publishes, with queue
// depths. main.cpp creates its ports from these declarations; the tests take topics and types from them;
// tests/unit/ipc/port_graph_test.cpp checks them against the other processes and docs/host-stack.md.
#pragma once

#include <array>

#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/ports.hpp"

namespace focrt::supervisor_ports {

inline constexpr const char* kProcess = "focrt-supervisor";

using ipc::PortCondition;

// The loop wakes on the transport's states (checks the motors, answers at once unless running) and on the
// controller's commands for that sample (vets and publishes them); both: the newest only.
inline constexpr ipc::SubscriberPort<interfaces::MotorStates> kMotorStates{.queue_capacity = 1,
                                                                           .wakes = true};
inline constexpr ipc::SubscriberPort<interfaces::JointCommands> kJointCommands{.queue_capacity = 1,
                                                                               .wakes = true};
// Read on each wake-up, never waited on: a silent controller must not stall the safety checks.
inline constexpr ipc::SubscriberPort<interfaces::ControllerHeartbeat> kControllerHeartbeat{.queue_capacity =
                                                                                               1};
// The transport's answers to the configuration push (before the RT loop); a few may arrive between polls.
inline constexpr ipc::SubscriberPort<interfaces::DiagnosticReply> kDiagnosticReply{.queue_capacity = 8,
                                                                                   .rt = false};
// Raw DDS setpoints from focrt-telemetry: the newest, read on each MotorStates wake-up and deliberately
// not on the WaitSet, so setpoints can never stand in for a silent transport.
inline constexpr ipc::SubscriberPort<interfaces::JointSetpoints> kJointSetpoints{
    .queue_capacity = 1, .when = PortCondition::kSetpointsEnabled};

// The only publisher of MotorCommands.
inline constexpr ipc::PublisherPort<interfaces::MotorCommands> kMotorCommands{};
// Every cycle; history 1 so `focrt status` and a late subscriber see the current state at once.
inline constexpr ipc::PublisherPort<interfaces::SupervisorStatus> kSupervisorStatus{.history_capacity = 1};
// 10 Hz loop health.
inline constexpr ipc::PublisherPort<interfaces::LoopStats> kLoopStats{.suffix = kProcess,
                                                                      .history_capacity = 1};
// `conf set` / `conf get` lines for the transport's diagnostic proxy (configuring only, before the RT loop).
inline constexpr ipc::PublisherPort<interfaces::DiagnosticRequest> kDiagnosticRequest{.rt = false};
// The setpoints clamped into the deployment's limits: the only setpoint topic the controller reads.
inline constexpr ipc::PublisherPort<interfaces::JointSetpoints> kVettedSetpoints{
    .suffix = interfaces::kVettedSetpointsSuffix, .when = PortCondition::kSetpointsEnabled};

inline constexpr std::array kPorts{ipc::port_info(kMotorStates),         ipc::port_info(kJointCommands),
                                   ipc::port_info(kControllerHeartbeat), ipc::port_info(kDiagnosticReply),
                                   ipc::port_info(kJointSetpoints),      ipc::port_info(kMotorCommands),
                                   ipc::port_info(kSupervisorStatus),    ipc::port_info(kLoopStats),
                                   ipc::port_info(kDiagnosticRequest),   ipc::port_info(kVettedSetpoints)};

}  // namespace focrt::supervisor_ports
