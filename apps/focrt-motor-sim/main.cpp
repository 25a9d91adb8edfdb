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
#include "focrt/rt/loop_watchdog.hpp"
#include "focrt/rt/process_setup.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/rt/systemd_notify.hpp"
#include "focrt/sim/sim_rig.hpp"
#include "focrt/sim/sim_runner.hpp"
#include "focrt/sim/sim_truth.hpp"
#include "focrt/stack_tools/loop_report.hpp"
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
  if (auto st = focrt::rt::install_stop_signal_handlers(); !st) {
    std::fprintf(stderr, "%s: %s\n", kProcess, st.message().c_str());
    return 1;
  }
  auto d = focrt::config::load_deployment(path);
  if (!d) {
    std::fprintf(stderr, "%s\n", d.error().c_str());
    return 1;
  }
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
    if (auto st = focrt::ipc::init_runtime(std::string(kProcess) + "-" + d->robot); !st) {
      std::fprintf(stderr, "%s: %s\n", kProcess, st.message().c_str());
      return 1;
    }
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
  const auto rtc = focrt::config::rt_config_for(*d, kProcess);
  if (!rtc) {
    std::fprintf(stderr, "%s: no process-table entry\n", kProcess);
    return 1;
  }
  const focrt::rt::RtSetupReport report = focrt::rt::setup_realtime(*rtc);
  if (!report.ok) {
    std::fprintf(stderr, "%s: %s\n", kProcess, report.message.c_str());
    return 1;
  }
  if (!report.message.empty()) std::fprintf(stderr, "%s: %s\n", kProcess, report.message.c_str());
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
      report.realtime ? "SCHED_FIFO" : "development fallback (not real-time)");
  std::fflush(stdout);

  // ---- loop
  fi::LoopStats stats{};
  std::strncpy(stats.process.data(), kProcess, stats.process.size() - 1);
  stats.pid = static_cast<std::uint32_t>(getpid());
  stats.period_ns = 1'000'000;
  stats.realtime = report.realtime ? 1 : 0;
  const std::int64_t start_ns = focrt::rt::now_ns();
  std::int64_t next_stats_ns = start_ns + 1'000'000'000;
  focrt::rt::StopFlag& stop = focrt::rt::process_stop_flag();
  // A loop that stops completing cycles (iceoryx publisher livelock) ends the process: docs/host-stack.md.
  auto watchdog = focrt::rt::LoopWatchdog::start(kProcess);
  if (!watchdog) {
    std::fprintf(stderr, "%s: %s\n", kProcess, watchdog.error().c_str());
    return 1;
  }
#if FOCRT_APP_ALLOC_GUARD
  focrt::rt::AllocationGuard guard;  // the stepping thread, from its first chunk on
#endif
  r.run(stop, [&](const focrt::sim::ChunkInfo& info) {
    (*watchdog)->beat();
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
    if (now >= next_stats_ns) {
      next_stats_ns += 1'000'000'000;
      const auto& s = r.stats();
      ++stats.seq;
      stats.publish_time_ns = now;
      stats.cycles = s.chunks;
      stats.overruns = s.late_chunks;
      stats.missed_periods = static_cast<std::uint64_t>(s.slipped_ns / 1'000'000);
      stats.dropped_samples = s.rx_ring_overflows;
      stats.wake_latency = focrt::stack_tools::summarize(r.lag());
      stats.cycle_time = focrt::stack_tools::summarize(r.compute_time());
      stats.cycle_time_buckets = r.compute_time().buckets();
      if (stats_pub) stats_pub->publish(stats);
      if (verbose) {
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
  (*watchdog)->stop();
  notifier.stopping();
  long long allocations = -1;
#if FOCRT_APP_ALLOC_GUARD
  allocations = static_cast<long long>(guard.allocations());
#endif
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
  focrt::stack_tools::LoopFigures fig;
  fig.cycles = s.chunks;
  fig.overruns = s.late_chunks;
  fig.missed_periods = static_cast<std::uint64_t>(s.slipped_ns / 1'000'000);
  fig.dropped_samples = s.rx_ring_overflows;
  fig.realtime = report.realtime;
  fig.period_ns = stats.period_ns;
  focrt::stack_tools::print_exit_line(stderr, kProcess, fig, allocations);
  return 0;
}
