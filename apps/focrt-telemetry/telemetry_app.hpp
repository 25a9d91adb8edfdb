// focrt-telemetry, the process: configure (load the deployment, create the observer-ring readers and the DDS
// bridge) → activate (the process-table scheduling: SCHED_OTHER on the non-RT core by default) → loop (wake
// on any shared-memory sample, hand every unread sample to the Bridge, once a second publish its own loop
// statistics) → stop on SIGTERM/SIGINT.
//
// Contract (every topic it touches):
//   reads (observer rings, ipc/observer_ring.hpp, robot = deployment.robot): MotorStates, MotorCommands,
//     JointCommands, SupervisorStatus, LoopStats.<process> for every RT process of the table. It holds no
//     iceoryx subscriber of an RT process: the rings are read-only for it, so however it dies or stalls the
//     writers cannot notice. A ring holds the writer's kObserverRingSlots samples; what is overwritten
//     before it is read is counted exactly and reported as its LoopStats.dropped_samples
//   publishes (DDS): rt/focrt/<robot>/{motor_states, motor_commands, joint_commands, supervisor_status,
//     faults, loop_stats}, rt/joint_states — each at its deployment rate
//   reads (DDS): rt/focrt/<robot>/setpoints only when telemetry.setpoints_enabled; then each accepted sample
//     (telemetry::SetpointTranslator: known joints, finite numbers; rejections counted and logged, never
//     forwarded) is published on the iceoryx topic JointSetpoints, which only focrt-supervisor reads (it
//     clamps and republishes JointSetpoints.vetted for focrt-impedance). Disabled: no reader, no publisher,
//     and no iceoryx runtime at all (it does not need RouDi).
// It must never run at or above an RT process's priority, and never block on the network.
#pragma once

#include <cstddef>
#include <cstdint>

#include "focrt/config/deployment.hpp"

namespace focrt::telemetry_app {

struct Options {
  double duration_s = 0.0;  // 0 = until SIGTERM/SIGINT
  bool verbose = false;     // a status line per second on stderr
};

// Runs the process; returns its exit status (0 clean stop, 1 start-up failure).
int run_telemetry(const config::Deployment& deployment, const Options& options);

}  // namespace focrt::telemetry_app
