// focrt-motor-sim: the robot's motor controllers, simulated. It creates every simulated bus of the
// deployment (SimBus segments), puts one SimulatedController (SIL firmware + register server + plant) per
// motor on its bus with the deployment's mechanical load (libs/sim SimRig), and runs them in real time in
// lock-step 1 ms chunks (libs/sim SimRunner), serving the host's frames between PWM periods.
//
// Topics ({"focrt", robot, ...}; declared in motor_sim_ports.hpp):
//   publishes  SimTruth (every chunk: true joint angles, foot position), LoopStats.focrt-motor-sim (1 Hz:
//              wake_latency = how far behind real time each chunk started; cycle_time = compute per chunk;
//              overruns = chunks that ended after the next release; missed_periods = ms given up by resyncs)
// SIGTERM/SIGINT: stops, removes its bus segments, exits 0.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "focrt/can/sim_bus.hpp"
#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/rt/systemd_notify.hpp"
#include "focrt/sim/sim_rig.hpp"
#include "focrt/sim/sim_runner.hpp"
#include "focrt/sim/sim_truth.hpp"
#include "focrt/stack_tools/rt_app.hpp"
#include "motor_sim_ports.hpp"
#if FOCRT_APP_ALLOC_GUARD
#include "focrt/rt/alloc_guard.hpp"
#endif

namespace {

constexpr const char* kProcess = focrt::motor_sim_ports::kProcess;
namespace fi = focrt::interfaces;

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  double duration_s = 0.0;
  unsigned substeps_arg = 1;
  double pwm_rate = 0.0;
  bool no_ipc = false;
  bool verbose = false;
  focrt::cli::OptionParser cli(
      kProcess,
      "  The robot's motor controllers, simulated (SIL firmware + plant per motor) on the deployment's\n"
      "  simulated buses, paced to real time. Every bus must be type: sim.");
  cli.add_deployment(&path)
      .add_duration(&duration_s)
      .add_unsigned("--plant-substeps", "N", &substeps_arg,
                    "RK4 substeps per PWM period in each motor plant (default 1)", 1, 64)
      .add_double("--pwm-rate", "HZ", &pwm_rate, "override simulation.pwm_rate_hz (whole periods per ms)",
                  focrt::cli::Range::between(15000.0, 60000.0))
      .add_flag("--no-ipc", &no_ipc, "do not publish SimTruth / LoopStats (runs without RouDi)")
      .add_verbose(&verbose);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const bool ipc = !no_ipc;
  const int substeps = static_cast<int>(substeps_arg);

  // ---- configure
  if (!focrt::stack_tools::install_stop_handlers(kProcess)) return 1;
  const auto d = focrt::stack_tools::load_deployment(path);
  if (!d) return 1;
  for (const auto& b : d->buses) {
    if (b.type != focrt::config::BusType::kSim) {
      std::fprintf(stderr,
                   "%s: bus %s is not simulated (type: socketcan); focrt-motor-sim only runs sim buses\n",
                   kProcess, b.name.c_str());
      return 1;
    }
  }
  auto rig_cfg = focrt::sim::rig_config_from(*d, substeps);
  if (!rig_cfg) {
    std::fprintf(stderr, "%s: %s\n", kProcess, rig_cfg.error().c_str());
    return 1;
  }
  if (pwm_rate > 0.0) rig_cfg->pwm_rate_Hz = pwm_rate;
  auto rig = focrt::sim::SimRig::create(*rig_cfg);
  if (!rig) {
    std::fprintf(stderr, "%s: %s\n", kProcess, rig.error().c_str());
    return 1;
  }

  // The buses: created here (the simulator is the hardware), removed on exit by the owning endpoints.
  focrt::can::SimBus::remove_stale_segments();
  std::vector<std::unique_ptr<focrt::can::Bus>> rx, tx;
  for (const auto& b : d->buses) {
    focrt::can::SimBusConfig bc;
    bc.timing.nominal_bps = static_cast<std::uint32_t>(b.arbitration_bitrate_bps);
    bc.timing.data_bps = static_cast<std::uint32_t>(b.data_bitrate_bps);
    auto owner = focrt::can::SimBus::create(b.interface, bc);
    if (!owner.bus) {
      std::fprintf(stderr, "%s: bus %s: %s (is another focrt-motor-sim running for robot %s?)\n", kProcess,
                   b.name.c_str(), owner.error.c_str(), d->robot.c_str());
      return 1;
    }
    auto reader = focrt::can::SimBus::open(b.interface);
    if (!reader.bus) {
      std::fprintf(stderr, "%s: bus %s: %s\n", kProcess, b.name.c_str(), reader.error.c_str());
      return 1;
    }
    tx.push_back(std::move(owner.bus));
    rx.push_back(std::move(reader.bus));
  }
  focrt::sim::SimRunnerOptions runner_options;
#if FOCRT_APP_ALLOC_GUARD
  runner_options.thread_allocation_count = &focrt::rt::AllocationGuard::thread_allocation_count;
#endif
  auto runner = focrt::sim::SimRunner::create(**rig, std::move(rx), std::move(tx), runner_options);
  if (!runner) {
    std::fprintf(stderr, "%s: %s\n", kProcess, runner.error().c_str());
    return 1;
  }

  std::optional<focrt::ipc::Publisher<focrt::sim::SimTruth>> truth_pub;
  std::optional<focrt::ipc::Publisher<fi::LoopStats>> stats_pub;
  if (ipc) {
    if (!focrt::stack_tools::init_ipc_runtime(kProcess, d->robot)) return 1;
    auto tp = focrt::ipc::create_publisher(d->robot, focrt::motor_sim_ports::kSimTruth);
    auto sp = focrt::ipc::create_publisher(d->robot, focrt::motor_sim_ports::kLoopStats);
    if (!tp || !sp) {
      std::fprintf(stderr, "%s: cannot create the iceoryx ports\n", kProcess);
      return 1;
    }
    truth_pub.emplace(std::move(tp.value()));
    stats_pub.emplace(std::move(sp.value()));
  }

  // ---- activate
  const auto report = focrt::stack_tools::activate_realtime(*d, kProcess);
  if (!report) return 1;
  auto& r = **runner;
  auto& sim = **rig;
  r.start();  // receiver threads inherit the CPU and scheduling just set
  // Ready: the buses exist and the controllers serve them (focrt launch and the systemd units start the
  // transport after this READY=1).
  focrt::rt::SystemdNotifier notifier;
  notifier.ready();
  std::printf(
      "%s: running robot %s, %zu simulated controllers on %zu buses, PWM %.0f Hz, %d plant substep%s, "
      "load %s, %s\n",
      kProcess, d->robot.c_str(), sim.motor_count(), d->buses.size(), rig_cfg->pwm_rate_Hz, substeps,
      substeps == 1 ? "" : "s",
      rig_cfg->load == focrt::sim::SimLoad::kLeg       ? "two-link leg"
      : rig_cfg->load == focrt::sim::SimLoad::kInertia ? "inertia"
                                                       : "none",
      report->realtime ? "SCHED_FIFO" : "development fallback (not real-time)");
  std::fflush(stdout);

  // ---- loop
  const std::int64_t start_ns = focrt::rt::now_ns();
  // One loop period is one 1 ms chunk.
  focrt::stack_tools::LoopStatsTicker stats(kProcess, 1'000'000, report->realtime, 1'000'000'000,
                                            start_ns + 1'000'000'000);
  // The loop's figures: overruns are late chunks, missed periods the ms given up by resyncs, dropped
  // samples the receive rings' overflows.
  auto count = [&] {
    const auto& s = r.stats();
    focrt::stack_tools::LoopFigures& f = stats.figures();
    f.cycles = s.chunks;
    f.overruns = s.late_chunks;
    f.missed_periods = static_cast<std::uint64_t>(s.slipped_ns / 1'000'000);
    f.dropped_samples = s.rx_ring_overflows;
  };
  focrt::rt::StopFlag& stop = focrt::rt::process_stop_flag();
  focrt::stack_tools::LoopGuard guard(kProcess);  // the stepping thread, from its first chunk on
  if (!guard.ok()) return 1;
  r.run(stop, [&](const focrt::sim::ChunkInfo& info) {
    guard.beat();
    notifier.kick_if_due(info.end_ns);
    if (truth_pub) {
      truth_pub->publish_with([&](focrt::sim::SimTruth& t) {
        t.motor_count = static_cast<std::uint32_t>(sim.motor_count());
        t.seq = info.chunk;
        t.sim_time_ns = static_cast<std::int64_t>(sim.time_s() * 1e9);
        t.publish_time_ns = focrt::rt::now_ns();
        for (std::size_t i = 0; i < sim.motor_count() && i < t.joints.size(); ++i) {
          t.joints[i].id = sim.config().motors[i].id;
          t.joints[i].position_rad = sim.joint_position_rad(i);
          t.joints[i].velocity_rad_s = sim.joint_velocity_rad_s(i);
        }
        if (const auto foot = sim.foot_position_m()) {
          t.foot_valid = 1;
          t.foot_x_m = foot->x;
          t.foot_z_m = foot->z;
        }
      });
    }
    const std::int64_t now = info.end_ns;
    if (stats.due(now)) {
      count();
      if (stats_pub) stats.publish(*stats_pub, r.lag(), r.compute_time());
      if (verbose) {
        const auto& s = r.stats();
        std::printf(
            "%s: sim %.3f s, behind %lld us (p99 %lld us), late chunks %llu, resyncs %llu, frames %llu\n",
            kProcess, sim.time_s(), static_cast<long long>(s.behind_ns / 1000),
            static_cast<long long>(r.lag().percentile_ns(0.99) / 1000),
            static_cast<unsigned long long>(s.late_chunks), static_cast<unsigned long long>(s.resyncs),
            static_cast<unsigned long long>(s.frames_in));
        std::fflush(stdout);
      }
    }
    if (duration_s > 0.0 && static_cast<double>(now - start_ns) * 1e-9 >= duration_s) stop.request();
  });

  // ---- deactivate
  guard.stop_watchdog();
  notifier.stopping();
  long long allocations = guard.allocations();
  r.stop();
  if (allocations >= 0) allocations += r.receiver_allocations();
  focrt::rt::leave_realtime();
  const auto& s = r.stats();
  const double wall_s = static_cast<double>(focrt::rt::now_ns() - start_ns) * 1e-9;
  std::printf(
      "%s: simulated %.3f s in %.3f s wall; chunks %llu, late %llu, resyncs %llu (slipped %.3f s); behind "
      "real "
      "time p50 %lld us p99 %lld us max %lld us; compute per 1 ms chunk p50 %lld us p99 %lld us; frames "
      "%llu, "
      "replies %llu, ring overflows %llu\n",
      kProcess, sim.time_s(), wall_s, static_cast<unsigned long long>(s.chunks),
      static_cast<unsigned long long>(s.late_chunks), static_cast<unsigned long long>(s.resyncs),
      static_cast<double>(s.slipped_ns) * 1e-9, static_cast<long long>(r.lag().percentile_ns(0.5) / 1000),
      static_cast<long long>(r.lag().percentile_ns(0.99) / 1000),
      static_cast<long long>(r.lag().max_ns() / 1000),
      static_cast<long long>(r.compute_time().percentile_ns(0.5) / 1000),
      static_cast<long long>(r.compute_time().percentile_ns(0.99) / 1000),
      static_cast<unsigned long long>(s.frames_in), static_cast<unsigned long long>(s.replies_out),
      static_cast<unsigned long long>(s.rx_ring_overflows));
  count();
  stats.print_exit_line(allocations);
  return 0;
}
