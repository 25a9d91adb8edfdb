// focrt-telemetry, the process: configure (load the deployment, create the iceoryx subscribers and the DDS
// bridge) → activate (the process-table scheduling: SCHED_OTHER on the non-RT core by default) → loop (wake
// on any shared-memory sample, hand every queued sample to the Bridge, once a second publish its own loop
// statistics) → stop on SIGTERM/SIGINT.
//
// Contract (every topic it touches):
//   subscribes (iceoryx, robot = deployment.robot): MotorStates, MotorCommands, JointCommands,
//     SupervisorStatus, LoopStats.<process> for every RT process of the table; each queue holds
//     `queue_capacity` samples and discards the oldest when full (the publishers never wait for it); the
//     loss is counted from the sequence numbers and reported as its LoopStats.dropped_samples
//   publishes (DDS): rt/focrt/<robot>/{motor_states, motor_commands, joint_commands, supervisor_status,
//     faults, loop_stats}, rt/joint_states — each at its deployment rate
//   reads (DDS): rt/focrt/<robot>/setpoints only when telemetry.setpoints_enabled; then each accepted sample
//     (telemetry::SetpointTranslator: known joints, finite numbers; rejections counted and logged, never
//     forwarded) is published on the iceoryx topic JointSetpoints, which only focrt-supervisor reads (it
//     clamps and republishes JointSetpoints.vetted for focrt-impedance). Disabled: no reader, no publisher.
// It must never run at or above an RT process's priority, and never block on the network.
#pragma once

#include <cstddef>
#include <cstdint>

#include "focrt/config/deployment.hpp"

namespace focrt::telemetry_app {

struct Options {
  double duration_s = 0.0;             // 0 = until SIGTERM/SIGINT
  std::uint64_t queue_capacity = 256;  // per shared-memory topic (256 ms at 1 kHz)
  bool verbose = false;                // a status line per second on stderr
};

// Runs the process; returns its exit status (0 clean stop, 1 start-up failure).
int run_telemetry(const config::Deployment& deployment, const Options& options);

}  // namespace focrt::telemetry_app
