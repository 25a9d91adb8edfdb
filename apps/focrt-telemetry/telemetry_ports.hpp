// focrt-telemetry's shared-memory ports ({"focrt", robot, ...}): it observes the RT processes' topics
// through their observer rings (it holds no iceoryx port of theirs) and, only with setpoints enabled,
// publishes the DDS setpoints it accepted. Its DDS side (libs/telemetry topics.hpp, qos.hpp) is the
// stack's external interface. telemetry_app.cpp creates its readers and publisher from these declarations;
// tests/unit/ipc/port_graph_test.cpp checks them against the other processes and docs/host-stack.md.
#pragma once

#include <array>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/ports.hpp"

namespace focrt::telemetry_ports {

inline constexpr const char* kProcess = "focrt-telemetry";

using ipc::PortCondition;

// Every sample the ring still holds when drained (every 1 ms while data flows).
inline constexpr ipc::ObserverPort<interfaces::MotorStates> kMotorStates{};
inline constexpr ipc::ObserverPort<interfaces::MotorCommands> kMotorCommands{};
inline constexpr ipc::ObserverPort<interfaces::JointCommands> kJointCommands{};
// The latest status and loop statistics are read on attach (DDS keeps them transient-local); each RT
// process's LoopStats, focrt-motor-sim's only when it runs.
inline constexpr ipc::ObserverPort<interfaces::SupervisorStatus> kSupervisorStatus{.backlog = 1};
inline constexpr std::array<ipc::ObserverPort<interfaces::LoopStats>, 4> kLoopStats{{
    {.suffix = "focrt-can-transport", .backlog = 1},
    {.suffix = "focrt-supervisor", .backlog = 1},
    {.suffix = "focrt-impedance", .backlog = 1},
    {.suffix = "focrt-motor-sim", .backlog = 1, .when = PortCondition::kSimulatedBus},
}};

// Each accepted DDS setpoint sample, joint names resolved, not limited: for the supervisor to vet.
inline constexpr ipc::PublisherPort<interfaces::JointSetpoints> kJointSetpoints{
    .rt = false, .when = PortCondition::kSetpointsEnabled};

inline constexpr std::array kPorts{
    ipc::port_info(kMotorStates),      ipc::port_info(kMotorCommands), ipc::port_info(kJointCommands),
    ipc::port_info(kSupervisorStatus), ipc::port_info(kLoopStats[0]),  ipc::port_info(kLoopStats[1]),
    ipc::port_info(kLoopStats[2]),     ipc::port_info(kLoopStats[3]),  ipc::port_info(kJointSetpoints)};

}  // namespace focrt::telemetry_ports
