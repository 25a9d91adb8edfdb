// The one table of every focrt process's scheduling: policy, priority, CPU and rate. Processes read their
// row from here (through config::effective_process_rt(), which applies the deployment's `processes:`
// overrides); nothing else in the tree hard-codes a priority. The reasons are part of the table.
//
// Layout for the 2-CPU reference machine: CPU 1 carries the robot cycle (transport → impedance →
// supervisor run one after another each millisecond, so they share a core without competing); CPU 0 carries
// everything that is not on the command path (the motor simulation standing in for the controllers'
// MCUs, telemetry, RouDi, the launcher, the shell). No priority is 99: that is the kernel's (watchdog,
// migration threads). On PREEMPT_RT, IRQ threads default to 50; raise the CAN interface's IRQ thread above
// the transport (e.g. 85) and leave the others alone.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "focrt/rt/process_setup.hpp"

namespace focrt::rt {

struct ProcessRtSpec {
  std::string_view name;  // executable name
  SchedPolicy policy;
  int priority;         // SCHED_FIFO priority (0 with kOther)
  int cpu;              // -1 = not pinned
  double rate_hz;       // cycle rate; data-triggered processes: the rate of the data they wait for
  bool data_triggered;  // wakes on data (WaitSet) rather than a timer
  std::string_view why;
};

inline constexpr std::array<ProcessRtSpec, 6> kProcessTable{{
    {"focrt-can-transport", SchedPolicy::kFifo, 80, 1, 1000.0, false,
     "Owns the cycle: it releases every robot cycle on its timer and must collect CAN replies before their "
     "deadline; anything that delays it delays everyone, so it is the highest focrt priority."},
    {"focrt-supervisor", SchedPolicy::kFifo, 75, 1, 1000.0, true,
     "Safety: must be able to preempt the controller (a controller stuck in a loop must not stop the "
     "heartbeat check), but runs after the transport has published the cycle's states."},
    {"focrt-impedance", SchedPolicy::kFifo, 70, 1, 1000.0, true,
     "The controller: wakes on MotorStates and must finish well inside the period; below the supervisor "
     "because its failure must be observable by the supervisor."},
    {"focrt-motor-sim", SchedPolicy::kFifo, 65, 0, 1000.0, false,
     "Stands in for the motor controllers' own MCUs, which never share a CPU with the host stack: its own "
     "core (CPU 0), FIFO so simulated firmware time tracks real time."},
    {"focrt-telemetry", SchedPolicy::kOther, 0, 0, 1000.0, true,
     "Best effort by design: SCHED_OTHER on the non-RT core; reads the RT processes' observer rings (it "
     "holds nothing of theirs, so it can never slow them), draining them every 1 ms while data flows and "
     "sleeping on them when idle, and publishes DDS at each topic's configured rate."},
    {"iox-roudi", SchedPolicy::kOther, 0, 0, 0.0, false,
     "Discovery and monitoring only, not on the data path (zero-copy transfers bypass it)."},
}};

constexpr std::optional<ProcessRtSpec> find_process_rt(std::string_view name) {
  for (const ProcessRtSpec& p : kProcessTable) {
    if (p.name == name) return p;
  }
  return std::nullopt;
}

}  // namespace focrt::rt
