// focrt-can-transport's ports ({"focrt", robot, ...}): what it subscribes to and publishes, with queue
// depths. main.cpp creates its ports from these declarations; the tests take topics and types from them;
// tests/unit/ipc/port_graph_test.cpp checks them against the other processes and docs/host-stack.md.
#pragma once

#include <array>
#include <string_view>

#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/ports.hpp"

namespace focrt::can_transport_ports {

inline constexpr const char* kProcess = "focrt-can-transport";

// The supervisor's vetted commands: only the newest matters (it is sent once, then it is stale).
inline constexpr ipc::SubscriberPort<interfaces::MotorCommands> kMotorCommands{.queue_capacity = 1};
// Diagnostic-console lines to tunnel, one round trip between cycles; a burst of requests waits its turn.
inline constexpr ipc::SubscriberPort<interfaces::DiagnosticRequest> kDiagnosticRequest{.queue_capacity = 16};

// One per cycle, released on the transport's timer: what wakes the controller and the supervisor.
inline constexpr ipc::PublisherPort<interfaces::MotorStates> kMotorStates{};
// The console's answers; a requester that subscribes late still gets the last few.
inline constexpr ipc::PublisherPort<interfaces::DiagnosticReply> kDiagnosticReply{.history_capacity = 4};
// 1 Hz loop health.
inline constexpr ipc::PublisherPort<interfaces::LoopStats> kLoopStats{.suffix = kProcess,
                                                                      .history_capacity = 1};

inline constexpr std::array kPorts{ipc::port_info(kMotorCommands), ipc::port_info(kDiagnosticRequest),
                                   ipc::port_info(kMotorStates), ipc::port_info(kDiagnosticReply),
                                   ipc::port_info(kLoopStats)};

}  // namespace focrt::can_transport_ports
