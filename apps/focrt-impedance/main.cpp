// focrt-impedance: the controller (robot::ImpedanceController): joint-space spring-damper or Cartesian
// impedance of the two-link leg, torque or moteus position-mode output (deployment `controller:`).
// Its ports, with their queue depths, are declared in impedance_ports.hpp:
//   subscribes: MotorStates (always the newest),
//               JointSetpoints.vetted (only when telemetry.setpoints_enabled: the supervisor's clamped copy
//               of the DDS setpoints; never the raw JointSetpoints)
//   publishes:  JointCommands, ControllerHeartbeat (every cycle), LoopStats.focrt-impedance (10 Hz)
// Lifecycle: configure → activate (SCHED_FIFO from the process table) → data-triggered loop on MotorStates
// → SIGTERM: publish an unhealthy heartbeat and no further commands (the supervisor takes the safe action).
#include <sched.h>

#include <cstdio>
#include <optional>
#include <string>

#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/robot/impedance.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/data_loop.hpp"
#include "focrt/rt/systemd_notify.hpp"
#include "focrt/stack_tools/rt_app.hpp"
#include "impedance_ports.hpp"

namespace {

constexpr const char* kName = focrt::impedance_ports::kProcess;
using namespace focrt;

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  cli::OptionParser cli(
      kName,
      "  Wakes on MotorStates and publishes JointCommands (plus a heartbeat) from the deployment's\n"
      "  controller: section (joint-space or Cartesian leg impedance, torque or position output).");
  cli.add_deployment(&path);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const auto dep = stack_tools::load_deployment(path);
  if (!dep) return 1;
  const config::Deployment& d = *dep;
  auto ctl_r = robot::ImpedanceController::create(d);
  if (!ctl_r) {
    std::fprintf(stderr, "%s: %s\n", kName, ctl_r.error().c_str());
    return 1;
  }
  robot::ImpedanceController& ctl = *ctl_r;
  const double rate_hz = stack_tools::process_rate_hz(d, kName);
  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  if (!stack_tools::install_stop_handlers(kName) || !stack_tools::init_ipc_runtime(kName, d.robot)) return 1;
  namespace ports = impedance_ports;
  auto states_sub = ipc::create_subscriber(d.robot, ports::kMotorStates);
  auto cmd_pub = ipc::create_publisher(d.robot, ports::kJointCommands);
  auto hb_pub = ipc::create_publisher(d.robot, ports::kControllerHeartbeat);
  auto stats_pub = ipc::create_publisher(d.robot, ports::kLoopStats);
  auto waiter = ipc::Waiter::create();
  if (!states_sub || !cmd_pub || !hb_pub || !stats_pub || !waiter) {
    std::fprintf(stderr, "%s: cannot create the iceoryx ports\n", kName);
    return 1;
  }
  // Setpoints disabled: no subscription at all. Enabled: read (not waited on) once per MotorStates cycle.
  std::optional<ipc::Subscriber<interfaces::JointSetpoints>> sp_sub;
  if (ctl.setpoints_enabled()) {
    auto sub = ipc::create_subscriber(d.robot, ports::kVettedSetpoints);
    if (!sub) {
      std::fprintf(stderr, "%s: %s\n", kName, sub.error().c_str());
      return 1;
    }
    sp_sub.emplace(std::move(sub.value()));
  }
  if (auto s = ipc::attach_if_wakes(*waiter, *states_sub, ports::kMotorStates); !s) {
    std::fprintf(stderr, "%s: %s\n", kName, s.message().c_str());
    return 1;
  }

  const auto rep = stack_tools::activate_realtime(d, kName);
  if (!rep) return 1;
  rt::SystemdNotifier notifier;
  notifier.ready();
  std::fprintf(stderr, "%s: running (robot %s, %s controller, %s, setpoints %s)\n", kName, d.robot.c_str(),
               ctl.cartesian() ? "cartesian" : "joint", rep->realtime ? "SCHED_FIFO" : "SCHED_OTHER fallback",
               ctl.setpoints_enabled() ? "enabled" : "disabled");

  interfaces::MotorStates states{};
  interfaces::JointSetpoints setpoints{};
  std::uint64_t seq = 0, hb_seq = 0;
  rt::LatencyHistogram wake;
  // Two missed producer periods are a deadline miss; one period of work is the budget.
  rt::DataTriggeredLoop loop(2 * period_ns, period_ns);
  stack_tools::DataLoopShell shell(kName, period_ns, rep->realtime, notifier);
  if (!shell.ok()) return 1;
  shell.run(
      loop, *waiter, *stats_pub, wake, [&] { return states_sub->sequence_gaps(); },
      [&](const rt::DataCycleInfo& info) {
        if (states_sub->take_latest(states) == 0) return;
        wake.record(info.wake_ns - states.publish_time_ns);
        if (sp_sub && sp_sub->take_latest(setpoints) > 0) ctl.on_setpoints(setpoints);
        cmd_pub->publish_with([&](interfaces::JointCommands& out) {
          ctl.update(states, out);
          out.seq = ++seq;
          out.publish_time_ns = rt::now_ns();
        });
        hb_pub->publish_with([&](interfaces::ControllerHeartbeat& hb) {
          hb.healthy = 1;
          hb.seq = ++hb_seq;
          hb.source_seq = states.seq;
          hb.publish_time_ns = rt::now_ns();
        });
      },
      [](const rt::DataCycleInfo&) {});  // no MotorStates in time: nothing to command (the shell reports)

  const long long allocations = shell.guard().finish();
  rt::leave_realtime();
  // Tell the supervisor at once that no more commands will come (it takes the safe action).
  hb_pub->publish_with([&](interfaces::ControllerHeartbeat& hb) {
    hb.healthy = 0;
    hb.seq = ++hb_seq;
    hb.source_seq = states.seq;
    hb.publish_time_ns = rt::now_ns();
  });
  notifier.stopping();
  shell.stats().set_counters(loop.counters(), states_sub->sequence_gaps());
  shell.stats().print_exit_line(allocations);
  if (ctl.setpoints_enabled()) {
    std::fprintf(stderr, "%s: setpoints applied %llu, held for age %llu joint-cycles%s\n", kName,
                 static_cast<unsigned long long>(ctl.setpoints_applied()),
                 static_cast<unsigned long long>(ctl.setpoint_timeouts()),
                 ctl.setpoint_mode() ? " (ended in setpoint mode)" : "");
  }
  return 0;
}
