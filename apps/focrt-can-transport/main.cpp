// focrt-can-transport: owns the deployment's CAN buses and releases the robot cycle. Each period it sends
// every motor one frame (the newest vetted command, if fresh and not yet sent, plus a query), collects the
// replies until the deadline, publishes one MotorStates, and between cycles tunnels one diagnostic-console
// round trip. The cycle logic is libs/transport (TransportCycle); this file is configure → activate →
// loop → deactivate around it.
//
// Topics ({"focrt", robot, ...}; declared with their queue depths in can_transport_ports.hpp):
//   subscribes  MotorCommands (the newest only), DiagnosticRequest
//   publishes   MotorStates (every cycle), DiagnosticReply, LoopStats.focrt-can-transport (1 Hz)
// SIGTERM/SIGINT: one stop frame to every motor, then exit 0.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "can_transport_ports.hpp"
#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/periodic_loop.hpp"
#include "focrt/rt/systemd_notify.hpp"
#include "focrt/stack_tools/rt_app.hpp"
#include "focrt/transport/cycle.hpp"
#include "focrt/transport/setup.hpp"

namespace {

constexpr const char* kProcess = focrt::can_transport_ports::kProcess;
namespace fi = focrt::interfaces;

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  double duration_s = 0.0;
  double deadline_fraction = 0.6;
  unsigned stale_after = 1;
  std::string wire = "compact";
  double bus_wait_s = 10.0;
  bool verbose = false;
  focrt::cli::OptionParser cli(
      kProcess,
      "  Owns the deployment's CAN buses: each period sends every motor its newest vetted command and a\n"
      "  query, collects the replies until the deadline and publishes one MotorStates.");
  cli.add_deployment(&path)
      .add_duration(&duration_s)
      .add_double("--deadline-fraction", "F", &deadline_fraction,
                  "reply deadline after the queries are sent, as a fraction of the period (default 0.6;\n"
                  "                          never later than 0.9 of the period after the release)",
                  focrt::cli::Range::between(0.05, 0.9))
      .add_unsigned("--stale-after", "N", &stale_after,
                    "flag a motor stale after N missed replies in a row (default 1)", 1)
      .add_choice(
          "--wire", {"compact", "float"}, &wire,
          "register resolutions on the cyclic frames (default compact: int16; refused when a motor's\n"
          "                          limits need more range than int16 has at its gear ratio)")
      .add_double("--bus-wait", "S", &bus_wait_s,
                  "wait up to S seconds for focrt-motor-sim's simulated buses (default 10)",
                  focrt::cli::Range::between(0.0, 600.0))
      .add_verbose(&verbose);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;

  // ---- configure
  if (!focrt::stack_tools::install_stop_handlers(kProcess)) return 1;
  const auto d = focrt::stack_tools::load_deployment(path);
  if (!d) return 1;
  auto setup = focrt::transport::transport_setup_from(*d);
  if (!setup) {
    std::fprintf(stderr, "%s: %s\n", kProcess, setup.error().c_str());
    return 1;
  }
  focrt::transport::TransportOptions opt = setup->options;
  opt.stale_after_misses = stale_after;
  if (wire == "float") {
    opt.wire = focrt::transport::float_wire_format();
  } else if (!setup->compact_range_problem.empty()) {
    // A reading that saturates below a limit would hide the joint passing it from the supervisor.
    std::fprintf(stderr,
                 "%s: %s: %s; lower that limit to what the compact (int16) registers report, or run with "
                 "--wire float\n",
                 kProcess, path.c_str(), setup->compact_range_problem.c_str());
    return 2;
  }
  const std::int64_t deadline_ns =
      static_cast<std::int64_t>(deadline_fraction * static_cast<double>(opt.period_ns));
  const std::int64_t diag_until_ns = opt.period_ns * 9 / 10;

  auto buses =
      focrt::transport::open_buses(*d, std::chrono::milliseconds(static_cast<long>(bus_wait_s * 1000)));
  if (!buses) {
    std::fprintf(stderr, "%s: %s\n", kProcess, buses.error().c_str());
    return 1;
  }
  auto cycle = focrt::transport::TransportCycle::create(setup->motors, buses->pointers(), opt);
  if (!cycle) {
    std::fprintf(stderr, "%s: %s\n", kProcess, cycle.error().c_str());
    return 1;
  }
  if (!focrt::stack_tools::init_ipc_runtime(kProcess, d->robot)) return 1;
  namespace ports = focrt::can_transport_ports;
  auto states_pub = focrt::ipc::create_publisher(d->robot, ports::kMotorStates);
  auto reply_pub = focrt::ipc::create_publisher(d->robot, ports::kDiagnosticReply);
  auto stats_pub = focrt::ipc::create_publisher(d->robot, ports::kLoopStats);
  auto cmd_sub = focrt::ipc::create_subscriber(d->robot, ports::kMotorCommands);
  auto req_sub = focrt::ipc::create_subscriber(d->robot, ports::kDiagnosticRequest);
  if (!states_pub || !reply_pub || !stats_pub || !cmd_sub || !req_sub) {
    std::fprintf(stderr, "%s: cannot create the iceoryx ports\n", kProcess);
    return 1;
  }

  // ---- activate
  const auto report = focrt::stack_tools::activate_realtime(*d, kProcess);
  if (!report) return 1;
  std::printf("%s: running robot %s, %zu motors on %zu buses, period %lld us, reply deadline %lld us, %s\n",
              kProcess, d->robot.c_str(), setup->motors.size(), d->buses.size(),
              static_cast<long long>(opt.period_ns / 1000), static_cast<long long>(deadline_ns / 1000),
              report->realtime ? "SCHED_FIFO" : "development fallback (not real-time)");
  std::fflush(stdout);
  focrt::rt::SystemdNotifier notifier;
  notifier.ready();

  // ---- loop (RT: no allocation, no logging except the optional once-a-second line)
  fi::MotorCommands commands{};
  fi::MotorStates states{};
  fi::DiagnosticRequest request{};
  fi::DiagnosticReply reply{};
  focrt::rt::PeriodicLoop loop(opt.period_ns);
  const std::int64_t start_ns = focrt::rt::now_ns();
  focrt::stack_tools::LoopStatsTicker stats(kProcess, opt.period_ns, report->realtime, 1'000'000'000,
                                            start_ns + 1'000'000'000);
  auto& t = *cycle;
  // The loop's figures: deadline misses are missed replies, dropped samples the commands' sequence gaps.
  auto count = [&] {
    focrt::stack_tools::LoopFigures& f = stats.figures();
    f.cycles = loop.counters().cycles;
    f.overruns = loop.counters().overruns;
    f.missed_periods = loop.counters().missed_periods;
    f.deadline_misses = t.counters().missed_replies;
    f.dropped_samples = cmd_sub->sequence_gaps();
  };
  focrt::stack_tools::LoopGuard guard(kProcess);
  if (!guard.ok()) return 1;
  loop.run([&](const focrt::rt::CycleInfo& info) {
    guard.beat();
    if (cmd_sub->take_latest(commands) > 0) t.offer_commands(commands);
    // The reply deadline counts from when the queries actually left (a late wake-up still gets the full
    // reply budget), but never past 0.9 of the period: the cycle must end before the next release.
    const std::int64_t sent_ns = focrt::rt::now_ns();
    t.begin_cycle(sent_ns);
    t.collect_replies(
        focrt::transport::reply_deadline_ns(info.release_ns, sent_ns, deadline_ns, diag_until_ns));
    t.finish_cycle(states, focrt::rt::now_ns());
    states_pub->publish(states);

    if (!t.diagnostic_active() && req_sub->take(request)) t.start_diagnostic(request, focrt::rt::now_ns());
    if (t.diagnostic_active() && t.diagnostic_step(focrt::rt::now_ns(), info.release_ns + diag_until_ns) &&
        t.take_diagnostic_reply(reply)) {
      reply.publish_time_ns = focrt::rt::now_ns();
      reply_pub->publish(reply);
    }

    const std::int64_t now = focrt::rt::now_ns();
    notifier.kick_if_due(now);
    if (stats.due(now)) {
      count();
      stats.publish(*stats_pub, loop.wake_latency(), loop.cycle_time());
      if (verbose) {
        const auto& c = t.counters();
        std::printf("%s: cycles %llu overruns %llu replies %llu missed %llu commands %llu query-only %llu\n",
                    kProcess, static_cast<unsigned long long>(c.cycles),
                    static_cast<unsigned long long>(loop.counters().overruns),
                    static_cast<unsigned long long>(c.replies),
                    static_cast<unsigned long long>(c.missed_replies),
                    static_cast<unsigned long long>(c.command_frames),
                    static_cast<unsigned long long>(c.query_only_frames));
        std::fflush(stdout);
      }
    }
    return duration_s <= 0.0 || static_cast<double>(now - start_ns) * 1e-9 < duration_s;
  });

  // ---- deactivate: the motors are left stopped, whatever the supervisor last commanded.
  const long long allocations = guard.finish();
  notifier.stopping();
  const std::size_t stopped = t.send_stop_all();
  focrt::rt::leave_realtime();
  const auto& c = t.counters();
  std::printf(
      "%s: stopped %zu/%zu motors; cycles %llu overruns %llu missed periods %llu; frames %llu (commands "
      "%llu, "
      "query-only %llu), replies %llu, missed replies %llu, late %llu, malformed %llu, send failures %llu; "
      "diagnostic requests %llu (timeouts %llu); wake latency p99 %lld us, cycle time p99 %lld us max %lld "
      "us\n",
      kProcess, stopped, t.motor_count(), static_cast<unsigned long long>(c.cycles),
      static_cast<unsigned long long>(loop.counters().overruns),
      static_cast<unsigned long long>(loop.counters().missed_periods),
      static_cast<unsigned long long>(c.frames_sent), static_cast<unsigned long long>(c.command_frames),
      static_cast<unsigned long long>(c.query_only_frames), static_cast<unsigned long long>(c.replies),
      static_cast<unsigned long long>(c.missed_replies), static_cast<unsigned long long>(c.late_frames),
      static_cast<unsigned long long>(c.malformed_frames), static_cast<unsigned long long>(c.send_failures),
      static_cast<unsigned long long>(c.diagnostic_requests),
      static_cast<unsigned long long>(c.diagnostic_timeouts),
      static_cast<long long>(loop.wake_latency().percentile_ns(0.99) / 1000),
      static_cast<long long>(loop.cycle_time().percentile_ns(0.99) / 1000),
      static_cast<long long>(loop.cycle_time().max_ns() / 1000));
  count();
  stats.print_exit_line(allocations);
  return 0;
}
