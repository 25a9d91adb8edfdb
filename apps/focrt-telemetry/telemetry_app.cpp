#include "telemetry_app.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/loop_stats.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/rt/systemd_notify.hpp"
#include "focrt/telemetry/bridge.hpp"
#include "focrt/telemetry/deployment.hpp"
#include "focrt/telemetry/setpoints.hpp"
#include "telemetry_ports.hpp"

namespace focrt::telemetry_app {
namespace {

namespace fi = focrt::interfaces;
namespace ft = focrt::telemetry;

constexpr const char* kProcess = telemetry_ports::kProcess;

// While samples arrive, the rings are drained on this period (the shared-memory rate: at 1 kHz about one
// sample per topic per drain; a ring holds 256).
constexpr std::int64_t kDrainPeriodNs = 1'000'000;

void sleep_until_ns(std::int64_t t_ns) {
  const timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (rt::process_stop_flag().requested()) return;
  }
}

// Rings are looked for (writer started) and re-checked (writer restarted) this often: one stat or shm_open
// per ring. A ring that appears is read from its start, and it holds 256 ms of MotorStates at 1 kHz.
constexpr std::int64_t kRefreshPeriodNs = 50'000'000;

void summary(const ft::BridgeCounters& c, std::uint64_t dropped) {
  auto line = [](const char* name, const ft::TopicCounters& t) {
    std::fprintf(stderr,
                 "  %-18s received %10" PRIu64 "  published %10" PRIu64 "  decimated %10" PRIu64
                 "  write failures %" PRIu64 "\n",
                 name, t.received, t.published, t.decimated, t.write_failures);
  };
  line("motor_states", c.motor_states);
  line("joint_states", c.joint_states);
  line("motor_commands", c.motor_commands);
  line("joint_commands", c.joint_commands);
  line("supervisor_status", c.supervisor_status);
  line("loop_stats", c.loop_stats);
  line("faults", c.faults);
  std::fprintf(stderr,
               "  shared-memory samples lost (overwritten in the observer rings before read): %" PRIu64 "\n",
               dropped);
}

}  // namespace

int run_telemetry(const config::Deployment& d, const Options& opt) {
  // ---- configure
  if (auto problem = ft::telemetry_priority_problem(d)) {
    std::fprintf(stderr, "%s: %s\n", kProcess, problem->c_str());
    return 1;
  }
  if (auto st = rt::install_stop_signal_handlers(); !st) {
    std::fprintf(stderr, "%s: %s\n", kProcess, st.message().c_str());
    return 1;
  }
  const std::string& robot = d.robot;
  // Observer rings, not iceoryx subscriptions: a reader holds nothing of the writer's, so this process can
  // die at any instruction without touching an RT process (docs/telemetry.md, "Why observer rings").
  // The latest supervisor status and loop statistics are read on attach (DDS keeps them transient-local).
  namespace ports = telemetry_ports;
  auto ms = ipc::observe(robot, ports::kMotorStates);
  auto mc = ipc::observe(robot, ports::kMotorCommands);
  auto jc = ipc::observe(robot, ports::kJointCommands);
  auto ss = ipc::observe(robot, ports::kSupervisorStatus);
  std::vector<ipc::ObserverReader<fi::LoopStats>> ls;
  const ipc::PortContext ports_here{.setpoints_enabled = d.telemetry.setpoints_enabled,
                                    .simulated_bus = d.uses_sim_bus()};
  for (const auto& p : ports::kLoopStats) {
    if (ipc::port_exists(p.when, ports_here)) ls.push_back(ipc::observe(robot, p));
  }
  std::vector<ipc::RingReader*> rings{&ms.ring(), &mc.ring(), &jc.ring(), &ss.ring()};
  for (auto& r : ls) rings.push_back(&r.ring());
  std::vector<std::string> reported;  // ring problems already logged (logged once each)
  auto refresh_rings = [&] {
    for (ipc::RingReader* r : rings) {
      r->refresh();
      const std::string& e = r->last_error();
      if (!e.empty() && std::find(reported.begin(), reported.end(), e) == reported.end()) {
        std::fprintf(stderr, "%s: warning: %s; not bridged until its writer matches\n", kProcess, e.c_str());
        reported.push_back(e);
      }
    }
  };
  refresh_rings();

  // Setpoint input: only when the deployment enables it. Disabled means no DDS reader (the Bridge) and no
  // shared-memory publisher here, so nothing can reach the supervisor or the controller.
  std::optional<ipc::Publisher<fi::JointSetpoints>> sp_pub;
  if (d.telemetry.setpoints_enabled) {
    if (auto st = ipc::init_runtime(std::string(kProcess) + "-" + d.robot); !st) {
      std::fprintf(stderr, "%s: %s\n", kProcess, st.message().c_str());
      return 1;
    }
    auto p = ipc::create_publisher(robot, ports::kJointSetpoints);
    if (!p) {
      std::fprintf(stderr, "%s: %s\n", kProcess, p.error().c_str());
      return 1;
    }
    sp_pub.emplace(std::move(p.value()));
  }
  ft::SetpointTranslator sp_in(ft::joints_from(d));
  std::uint64_t sp_seq = 0, sp_publish_failures = 0;
  std::int64_t sp_last_log_ns = 0;
  std::uint64_t sp_rejected_unlogged = 0;

  std::string warning;
  const ft::BridgeConfig bc = ft::bridge_config_from(d, &warning);
  if (!warning.empty()) std::fprintf(stderr, "%s: warning: %s\n", kProcess, warning.c_str());
  std::string error;
  auto bridge = ft::Bridge::create(bc, &error);
  if (!bridge) {
    std::fprintf(stderr, "%s: %s\n", kProcess, error.c_str());
    return 1;
  }

  // ---- activate (after the iceoryx and Cyclone threads exist, so they keep the default policy)
  const auto rtc = config::rt_config_for(d, kProcess);
  if (!rtc) return 1;
  rt::RtConfig rc = *rtc;
  rc.lock_memory = false;  // best effort by design; Cyclone grows its buffers on demand
  const rt::RtSetupReport report = rt::setup_realtime(rc);
  if (!report.ok) {
    std::fprintf(stderr, "%s: %s\n", kProcess, report.message.c_str());
    return 1;
  }
  if (!report.message.empty()) std::fprintf(stderr, "%s: %s\n", kProcess, report.message.c_str());
  rt::SystemdNotifier notifier;
  notifier.ready();
  std::fprintf(stderr, "%s: bridging robot '%s' to DDS domain %d (motor_states %.0f Hz); Ctrl-C to stop\n",
               kProcess, robot.c_str(), d.telemetry.domain_id, bc.motor_states_hz);
  std::fprintf(stderr, "%s: setpoint input %s\n", kProcess,
               sp_pub ? "ENABLED: DDS setpoints go to focrt-supervisor for vetting (JointSetpoints)"
                      : "disabled (no DDS reader)");

  // ---- loop
  rt::LatencyHistogram work;  // time to drain one wake-up's samples
  rt::LatencyHistogram wake;  // sample publish → bridge take (shared-memory delivery + scheduling)
  fi::LoopStats own;
  std::snprintf(own.process.data(), own.process.size(), "%s", kProcess);
  own.pid = static_cast<std::uint32_t>(getpid());
  own.period_ns = 0;
  own.realtime = report.realtime ? 1 : 0;
  const std::int64_t start = ft::monotonic_now_ns();
  std::int64_t next_stats = start + 1'000'000'000;
  auto dropped = [&]() {
    std::uint64_t n = 0;
    for (const ipc::RingReader* r : rings) n += r->counters().lost;
    return n;
  };
  std::int64_t next_refresh = start + kRefreshPeriodNs;
  bool drained_any = false;
  std::int64_t next_drain = start;
  auto& stop = rt::process_stop_flag();
  while (!stop.requested()) {
    const std::int64_t now = ft::monotonic_now_ns();
    if (opt.duration_s > 0.0 && static_cast<double>(now - start) * 1e-9 >= opt.duration_s) break;
    // While data flows this is a loop at kDrainPeriodNs on its own timer: the rings are drained and no
    // writer is ever asked to wake anyone (a FUTEX_WAKE costs the RT publisher tens of µs on this VM).
    // Only when a drain found nothing does it sleep on the rings' wake words, so an idle stack costs
    // nothing and the first sample after a pause wakes it. Setpoints arrive over DDS, which has no ring to
    // wait on: with the input enabled that sleep is at most 10 ms (the supervisor's timeout is 0.2 s).
    if (drained_any) {
      next_drain = std::max(next_drain + kDrainPeriodNs, ft::monotonic_now_ns() - kDrainPeriodNs);
      sleep_until_ns(next_drain);
    } else {
      (void)ipc::RingReader::wait_any(rings, sp_pub ? 10'000'000 : 50'000'000);
      next_drain = ft::monotonic_now_ns();
    }
    const std::int64_t t0 = ft::monotonic_now_ns();
    if (t0 >= next_refresh) {
      next_refresh = t0 + kRefreshPeriodNs;
      refresh_rings();
    }
    bool any = false;
    fi::MotorStates ms_in;
    while (ms.take(ms_in)) {
      const std::int64_t t = ft::monotonic_now_ns();
      wake.record(t - ms_in.publish_time_ns);
      bridge->on_motor_states(ms_in, t);
      any = true;
    }
    fi::MotorCommands mc_in;
    while (mc.take(mc_in)) {
      bridge->on_motor_commands(mc_in, ft::monotonic_now_ns());
      any = true;
    }
    fi::JointCommands jc_in;
    while (jc.take(jc_in)) {
      bridge->on_joint_commands(jc_in, ft::monotonic_now_ns());
      any = true;
    }
    fi::SupervisorStatus ss_in;
    while (ss.take(ss_in)) {
      bridge->on_supervisor_status(ss_in, ft::monotonic_now_ns());
      any = true;
    }
    fi::LoopStats ls_in;
    for (auto& r : ls) {
      while (r.take(ls_in)) {
        bridge->on_loop_stats(ls_in, ft::monotonic_now_ns());
        any = true;
      }
    }
    if (sp_pub) {
      bridge->take_setpoints([&](const focrt_msg_Setpoints& in) {
        const std::int64_t t = ft::monotonic_now_ns();
        fi::JointSetpoints out;
        const ft::SetpointRejection r = sp_in.translate(in, t, out);
        if (r != ft::SetpointRejection::kNone) {
          // Logged, at most once a second (a flood of bad samples must not flood the log); all counted.
          if (t - sp_last_log_ns >= 1'000'000'000) {
            std::fprintf(stderr, "%s: setpoint seq %" PRIu64 " rejected: %s (entry %u)%s; not forwarded\n",
                         kProcess, in.seq, ft::to_string(r), sp_in.last_rejected_index(),
                         sp_rejected_unlogged > 0 ? " (+ earlier rejections not logged)" : "");
            sp_last_log_ns = t;
            sp_rejected_unlogged = 0;
          } else {
            ++sp_rejected_unlogged;
          }
          return;
        }
        out.seq = ++sp_seq;
        out.publish_time_ns = ft::monotonic_now_ns();
        if (!sp_pub->publish(out)) ++sp_publish_failures;
      });
    }
    drained_any = any;
    const std::int64_t t1 = ft::monotonic_now_ns();
    if (any) {
      work.record(t1 - t0);
      ++own.cycles;
    }
    notifier.kick_if_due(t1);
    if (t1 >= next_stats) {
      next_stats += 1'000'000'000;
      own.seq += 1;
      own.publish_time_ns = t1;
      own.dropped_samples = dropped();
      own.wake_latency = rt::summarize(wake);
      own.cycle_time = rt::summarize(work);
      const std::size_t nb = std::min(own.cycle_time_buckets.size(), work.buckets().size());
      std::copy_n(work.buckets().begin(), nb, own.cycle_time_buckets.begin());
      bridge->on_loop_stats(own, t1);
      if (opt.verbose) {
        const auto& c = bridge->counters();
        std::fprintf(stderr,
                     "%s: motor_states in %" PRIu64 " out %" PRIu64 "  subscribers %u  dropped %" PRIu64
                     "  wake p99 %.1f us\n",
                     kProcess, c.motor_states.received, c.motor_states.published,
                     bridge->subscribers(ft::TopicKind::kMotorStates), own.dropped_samples,
                     static_cast<double>(own.wake_latency.p99_ns) * 1e-3);
      }
    }
  }

  // ---- deactivate
  notifier.stopping();
  std::fprintf(stderr, "%s: stopped\n", kProcess);
  summary(bridge->counters(), dropped());
  if (sp_pub) {
    const ft::SetpointInputCounters& c = sp_in.counters();
    std::fprintf(stderr,
                 "  setpoints          received %10" PRIu64 "  forwarded %10" PRIu64 "  rejected %10" PRIu64,
                 bridge->counters().setpoints.received, sp_seq, c.rejected);
    for (std::size_t i = 1; i < ft::kSetpointRejectionCount; ++i) {
      if (c.by_reason[i] != 0)
        std::fprintf(stderr, "  [%s: %" PRIu64 "]", ft::to_string(static_cast<ft::SetpointRejection>(i)),
                     c.by_reason[i]);
    }
    std::fprintf(stderr, "  publish failures %" PRIu64 "\n", sp_publish_failures);
  }
  return 0;
}

}  // namespace focrt::telemetry_app
