// focrt-supervisor: FOC supervision and safety, the only publisher of MotorCommands (robot::Supervisor).
// Its ports, with their queue depths, are declared in supervisor_ports.hpp:
//   subscribes: MotorStates, JointCommands, ControllerHeartbeat, DiagnosticReply (configuring only),
//               JointSetpoints (only when telemetry.setpoints_enabled: raw DDS setpoints)
//   publishes:  MotorCommands, SupervisorStatus (every cycle), LoopStats.focrt-supervisor (10 Hz),
//               DiagnosticRequest (configuring only),
//               JointSetpoints.vetted (only when setpoints are enabled: clamped into the limits, for the
//               controller)
// Lifecycle: configure (deployment, ports) → push the motors' firmware keys through the transport's
// diagnostic proxy and read them back, answering every MotorStates with stop commands meanwhile → activate
// (SCHED_FIFO from the process table) → data-triggered loop on MotorStates + JointCommands → SIGTERM: stop
// every motor, exit 0.
#include <unistd.h>

#include <sched.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <optional>
#include <string>

#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/robot/config_push.hpp"
#include "focrt/robot/supervisor.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/data_loop.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/rt/systemd_notify.hpp"
#include "focrt/stack_tools/rt_app.hpp"
#include "supervisor_ports.hpp"

namespace {

constexpr const char* kName = focrt::supervisor_ports::kProcess;
using namespace focrt;

// The configuration push's view of this process's ports (supervisor_ports.hpp).
class PushPorts final : public robot::ConfigPushPorts {
 public:
  using PublishCommands = std::function<void(const interfaces::MotorCommands&, std::int64_t)>;
  using PublishStatus = std::function<void(std::int64_t)>;
  PushPorts(ipc::Subscriber<interfaces::MotorStates>& states,
            ipc::Subscriber<interfaces::JointCommands>& cmds,
            ipc::Subscriber<interfaces::DiagnosticReply>& replies,
            ipc::Publisher<interfaces::DiagnosticRequest>& requests, PublishCommands publish_commands,
            PublishStatus publish_status)
      : states_(states),
        cmds_(cmds),
        replies_(replies),
        requests_(requests),
        publish_commands_(std::move(publish_commands)),
        publish_status_(std::move(publish_status)) {}

  bool take_states(interfaces::MotorStates& out) override { return states_.take_latest(out) > 0; }
  void drop_joint_commands() override { cmds_.take_latest(dropped_); }
  void publish_commands(const interfaces::MotorCommands& c, std::int64_t now) override {
    publish_commands_(c, now);
  }
  void publish_status(std::int64_t now) override { publish_status_(now); }
  bool take_reply(interfaces::DiagnosticReply& out) override { return replies_.take(out); }
  void send_request(const interfaces::DiagnosticRequest& r) override { requests_.publish(r); }

 private:
  ipc::Subscriber<interfaces::MotorStates>& states_;
  ipc::Subscriber<interfaces::JointCommands>& cmds_;
  ipc::Subscriber<interfaces::DiagnosticReply>& replies_;
  ipc::Publisher<interfaces::DiagnosticRequest>& requests_;
  PublishCommands publish_commands_;
  PublishStatus publish_status_;
  interfaces::JointCommands dropped_{};
};

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  cli::OptionParser cli(
      kName,
      "  The only source of MotorCommands: pushes each motor's firmware keys (motors[].firmware) through\n"
      "  focrt-can-transport's diagnostic proxy and reads them back, then forwards the controller's\n"
      "  JointCommands after vetting them against the deployment's limits, and commands the safe action\n"
      "  (supervisor.safe_action) on any fault. SIGTERM/SIGINT stop every motor and end the process.");
  cli.add_deployment(&path);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  // ---- configure
  const auto dep = stack_tools::load_deployment(path);
  if (!dep) return 1;
  const config::Deployment& d = *dep;
  const double rate_hz = stack_tools::process_rate_hz(d, kName);
  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  auto sup_r = robot::Supervisor::create(d, rate_hz);
  if (!sup_r) {
    std::fprintf(stderr, "%s: %s\n", kName, sup_r.error().c_str());
    return 1;
  }
  robot::Supervisor& sup = *sup_r;
  if (!stack_tools::install_stop_handlers(kName) || !stack_tools::init_ipc_runtime(kName, d.robot)) return 1;
  namespace ports = supervisor_ports;
  auto states_sub = ipc::create_subscriber(d.robot, ports::kMotorStates);
  auto cmds_sub = ipc::create_subscriber(d.robot, ports::kJointCommands);
  auto hb_sub = ipc::create_subscriber(d.robot, ports::kControllerHeartbeat);
  auto diag_sub = ipc::create_subscriber(d.robot, ports::kDiagnosticReply);
  auto out_pub = ipc::create_publisher(d.robot, ports::kMotorCommands);
  auto status_pub = ipc::create_publisher(d.robot, ports::kSupervisorStatus);
  auto stats_pub = ipc::create_publisher(d.robot, ports::kLoopStats);
  auto diag_pub = ipc::create_publisher(d.robot, ports::kDiagnosticRequest);
  auto waiter = ipc::Waiter::create();
  if (!states_sub || !cmds_sub || !hb_sub || !diag_sub || !out_pub || !status_pub || !stats_pub ||
      !diag_pub || !waiter) {
    std::fprintf(stderr, "%s: cannot create the iceoryx ports\n", kName);
    return 1;
  }
  // Setpoints: ports exist only when the deployment enables them. The raw topic is read on each MotorStates
  // wake-up, not attached to the WaitSet: a setpoint stream must never stand in for the transport's states
  // (the loop's deadline is what detects a silent transport).
  std::optional<ipc::Subscriber<interfaces::JointSetpoints>> sp_sub;
  std::optional<ipc::Publisher<interfaces::JointSetpoints>> sp_pub;
  if (d.telemetry.setpoints_enabled) {
    auto sub = ipc::create_subscriber(d.robot, ports::kJointSetpoints);
    auto pub = ipc::create_publisher(d.robot, ports::kVettedSetpoints);
    if (!sub || !pub) {
      std::fprintf(stderr, "%s: cannot create the setpoint ports\n", kName);
      return 1;
    }
    sp_sub.emplace(std::move(sub.value()));
    sp_pub.emplace(std::move(pub.value()));
  }
  // The WaitSet: MotorStates and JointCommands (the ports declared to wake the loop).
  for (const rt::Status& s : {ipc::attach_if_wakes(*waiter, *states_sub, ports::kMotorStates),
                              ipc::attach_if_wakes(*waiter, *cmds_sub, ports::kJointCommands),
                              ipc::attach_if_wakes(*waiter, *hb_sub, ports::kControllerHeartbeat)}) {
    if (!s) {
      std::fprintf(stderr, "%s: %s\n", kName, s.message().c_str());
      return 1;
    }
  }

  interfaces::MotorCommands out{};
  interfaces::MotorStates states{};
  interfaces::JointCommands cmds{};
  interfaces::ControllerHeartbeat hb{};
  interfaces::SupervisorStatus status{};
  interfaces::JointSetpoints sp_in{}, sp_out{};
  std::uint64_t out_seq = 0, status_seq = 0, sp_seq = 0;
  // RT: vets the newest raw setpoint, if one arrived, and republishes it for the controller (a rejected
  // one is not republished: the controller keeps, then holds, its previous reference).
  auto vet_setpoints = [&] {
    if (!sp_sub || sp_sub->take_latest(sp_in) == 0) return;
    if (!sup.on_setpoints(sp_in, sp_out)) return;
    sp_out.seq = ++sp_seq;
    sp_out.publish_time_ns = rt::now_ns();
    sp_pub->publish(sp_out);
  };
  auto publish_out = [&](std::int64_t now) {
    out.seq = ++out_seq;
    out.publish_time_ns = now;
    out_pub->publish(out);
  };
  auto publish_status = [&](std::int64_t now) {
    sup.fill_status(status, now);
    status.seq = ++status_seq;
    status.publish_time_ns = now;
    status_pub->publish(status);
  };

  // ---- configure the motors (not RT: strings): robot::ConfigPush over the diagnostic ports, answering
  // every MotorStates with stop commands meanwhile.
  if (sup.needs_configuration()) {
    PushPorts io(
        *states_sub, *cmds_sub, *diag_sub, *diag_pub,
        [&](const interfaces::MotorCommands& c, std::int64_t now) {
          out = c;
          publish_out(now);
        },
        publish_status);
    robot::ConfigPush push(d, sup, io, robot::ConfigPush::Options{});
    std::fprintf(stderr, "%s: configuring %zu firmware keys\n", kName, push.keys());
    while (!rt::process_stop_flag().requested() && push.step(rt::now_ns())) waiter->wait_for_ns(5'000'000);
    push.finish(rt::now_ns());
    std::fprintf(stderr, "%s: %s\n", kName, push.summary().c_str());
  }

  // ---- activate
  const auto rep = stack_tools::activate_realtime(d, kName);
  if (!rep) return 1;
  rt::SystemdNotifier notifier;
  notifier.ready();
  std::fprintf(stderr, "%s: running (robot %s, %s, heartbeat timeout %u cycles, safe action %s)\n", kName,
               d.robot.c_str(), rep->realtime ? "SCHED_FIFO" : "SCHED_OTHER fallback",
               sup.heartbeat_timeout_cycles(),
               d.supervisor.safe_action == interfaces::SafeAction::kDamp ? "damp" : "stop");

  // ---- loop. The deadline: MotorStates missing for 20 cycles means the transport is gone.
  rt::DataTriggeredLoop loop(20 * period_ns, period_ns);
  rt::LatencyHistogram wake;  // states publish → supervisor wake
  stack_tools::DataLoopShell shell(kName, period_ns, rep->realtime, notifier);
  if (!shell.ok()) return 1;
  shell.run(
      loop, *waiter, *stats_pub, wake, [&] { return states_sub->sequence_gaps(); },
      [&](const rt::DataCycleInfo& info) {
        const std::int64_t now = info.wake_ns;
        if (hb_sub->take_latest(hb) > 0) sup.on_heartbeat(hb, now);
        bool new_states = false;
        if (states_sub->take_latest(states) > 0) {
          new_states = true;
          wake.record(now - states.publish_time_ns);
          if (sup.on_motor_states(states, now, out)) publish_out(rt::now_ns());
          vet_setpoints();
        }
        if (cmds_sub->take_latest(cmds) > 0) {
          if (sup.on_joint_commands(cmds, now, out)) publish_out(rt::now_ns());
        }
        if (new_states) publish_status(rt::now_ns());
      },
      [&](const rt::DataCycleInfo& info) {
        if (sup.on_states_timeout(info.wake_ns, out)) publish_out(rt::now_ns());
        publish_status(rt::now_ns());
      });

  // ---- deactivate: every motor stopped.
  shell.guard().stop_watchdog();
  const std::int64_t now = rt::now_ns();
  sup.shutdown(now, out);
  publish_out(now);
  publish_status(now);
  const long long allocations = shell.guard().allocations();
  rt::leave_realtime();
  notifier.stopping();
  shell.stats().set_counters(loop.counters(), states_sub->sequence_gaps());
  shell.stats().print_exit_line(allocations);
  return 0;
}
