// StackProbe: watches a running stack from outside (the `focrt launch --demo` status line and summary, the
// `./dev bench` stack figures, `focrt status`). It reads MotorStates, MotorCommands, SupervisorStatus and
// every process's LoopStats from their observer rings (ipc/observer_ring.hpp: it holds nothing of the RT
// processes', so it cannot disturb them however it ends) and, from the messages' own timestamps, measures
//   end-to-end latency = MotorCommands.publish_time_ns − MotorStates.publish_time_ns of the states sample the
//                        commands answer (source_seq), for vetted commands (supervisor running): the moment
//                        the vetted command becomes visible to the transport, minus the moment the states
//                        were;
//   cycle rate         = MotorStates samples per second;
//   foot tracking      = |foot(q) − xref(sample_time)| for a Cartesian leg (q: MotorStates, joint units),
//   after the start-up move and
//                        kTrackingSettleS of settling (impedance.hpp: the reference is a function of time).
// Needs no iceoryx runtime. poll() is cheap but not RT (it is called from the launcher's 20 Hz loop); the
// rings hold 256 samples, so poll at least every 200 ms at 1 kHz.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/status.hpp"

namespace focrt::stack_tools {

inline constexpr double kTrackingSettleS = 1.0;

struct ProbeSummary {
  std::uint64_t states = 0;       // MotorStates samples seen
  std::uint64_t states_gaps = 0;  // samples overwritten in the ring before the probe read them
  std::uint64_t vetted = 0;       // vetted MotorCommands matched to their states
  double cycle_rate_hz = 0.0;     // over the whole run
  rt::LatencyHistogram e2e;       // end-to-end latency (see above)
  std::uint64_t tracking_samples = 0;
  double tracking_rms_m = 0.0;
  double tracking_max_m = 0.0;
  interfaces::SupervisorStatus supervisor{};
  bool have_supervisor = false;
  interfaces::MotorStates last_states{};
  std::vector<interfaces::LoopStats> loop_stats;  // newest per process (process name inside)
};

class StackProbe {
 public:
  static rt::Result<StackProbe> create(const config::Deployment& d);
  StackProbe(StackProbe&&) noexcept;
  StackProbe& operator=(StackProbe&&) noexcept;
  ~StackProbe();

  void poll();
  const ProbeSummary& summary() const;
  // Joint positions of the newest states, deployment order (MotorStates are in joint units already).
  std::vector<double> joint_positions() const;
  // Cycle rate over the last poll interval.
  double recent_rate_hz() const;

 private:
  struct Impl;
  explicit StackProbe(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace focrt::stack_tools
