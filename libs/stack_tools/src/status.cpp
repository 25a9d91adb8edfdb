#include "focrt/stack_tools/status.hpp"

#include <chrono>
#include <thread>

#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/stack_tools/stack_probe.hpp"

namespace focrt::stack_tools {
namespace {

std::string fmt_us(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", static_cast<double>(ns) / 1000.0);
  return b;
}

}  // namespace

void add_status_options(cli::OptionParser& p, StatusOptions& o) {
  p.synopsis({"[--deployment FILE | --robot NAME] [--watch]"})
      .add_string("--deployment", "FILE", &o.deployment_path, "the robot's deployment (names its joints)")
      .add_string("--robot", "NAME", &o.robot, "the robot's name, without a deployment")
      .add_flag("--watch", &o.watch, "report every half second until SIGINT/SIGTERM");
}

int run_status(const StatusOptions& o, const std::function<bool()>& stop_requested, std::FILE* out,
               std::FILE* err) {
  if (o.deployment_path.empty() && o.robot.empty()) {
    std::fprintf(err, "focrt status: --deployment FILE or --robot NAME is required\n");
    return 2;
  }
  config::Deployment d;
  if (!o.deployment_path.empty()) {
    auto dep = config::load_deployment(o.deployment_path);
    if (!dep) {
      std::fprintf(err, "%s\n", dep.error().c_str());
      return 2;
    }
    d = *dep;
  } else {
    d.robot = o.robot;
  }
  if (!ipc::roudi_running()) {
    std::fprintf(err, "focrt status: %s\n", ipc::roudi_not_running_message().c_str());
    return 1;
  }
  auto p = StackProbe::create(d);
  if (!p) {
    std::fprintf(err, "focrt status: %s\n", p.error().c_str());
    return 1;
  }
  do {
    for (int i = 0; i < 10 && !stop_requested(); ++i) {
      p->poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    p->poll();
    const ProbeSummary& s = p->summary();
    if (s.states == 0) {
      std::fprintf(out, "robot %s: no MotorStates in 0.5 s (is the stack running?)\n", d.robot.c_str());
    } else {
      std::fprintf(out, "robot %s: %.0f Hz, end-to-end p50 %s us p99 %s us max %s us\n", d.robot.c_str(),
                   p->recent_rate_hz(), fmt_us(s.e2e.percentile_ns(0.5)).c_str(),
                   fmt_us(s.e2e.percentile_ns(0.99)).c_str(), fmt_us(s.e2e.max_ns()).c_str());
    }
    if (s.have_supervisor) {
      std::fprintf(
          out,
          "supervisor: %s, safe action %s, fault %s (motor %u, code %u), heartbeat age %.1f ms, %llu "
          "commands "
          "limited\n",
          interfaces::supervisor_state_name(s.supervisor.state),
          s.supervisor.safe_action == interfaces::SafeAction::kDamp ? "damp" : "stop",
          fault_reason_name(s.supervisor.fault_reason), s.supervisor.faulted_motor_id,
          s.supervisor.fault_code, static_cast<double>(s.supervisor.last_heartbeat_age_ns) * 1e-6,
          static_cast<unsigned long long>(s.supervisor.commands_limited));
      const auto& sv = s.supervisor;
      if (sv.setpoints_vetted != 0 || sv.setpoints_rejected != 0) {
        static const char* const kFields[] = {"none", "position", "velocity", "feed-forward torque"};
        const auto f = static_cast<unsigned>(sv.last_setpoint_clamp_field);
        std::fprintf(
            out,
            "setpoints: %llu vetted, %llu clamped, %llu rejected; last clamp motor %u %s %+.4f -> %+.4f\n",
            static_cast<unsigned long long>(sv.setpoints_vetted),
            static_cast<unsigned long long>(sv.setpoints_clamped),
            static_cast<unsigned long long>(sv.setpoints_rejected), sv.last_setpoint_clamp_motor_id,
            f < 4 ? kFields[f] : "?", sv.last_setpoint_clamp_requested, sv.last_setpoint_clamp_applied);
      }
    } else {
      std::fprintf(out, "supervisor: no status\n");
    }
    const auto& ms = s.last_states;
    for (std::size_t i = 0; i < ms.motor_count && i < interfaces::kMaxMotors; ++i) {
      const auto& m = ms.motors[i];
      const config::MotorConfig* mc = d.find_motor(m.id);
      std::fprintf(out,
                   "  motor %3u %-12s mode %2u fault %3u %s pos %+8.4f rad vel %+8.3f rad/s torque %+7.3f Nm "
                   "T %5.1f C\n",
                   m.id, mc ? mc->joint.c_str() : "?", static_cast<unsigned>(m.mode), m.fault,
                   m.stale ? "STALE" : "ok   ", m.position_rad, m.velocity_rad_s, m.torque_Nm,
                   m.motor_temp_C);
    }
    for (const auto& ls : s.loop_stats) {
      std::fprintf(out, "  %-20s pid %u cycles %llu overruns %llu cycle p99 %s us max %s us%s\n",
                   ls.process.data(), ls.pid, static_cast<unsigned long long>(ls.cycles),
                   static_cast<unsigned long long>(ls.overruns), fmt_us(ls.cycle_time.p99_ns).c_str(),
                   fmt_us(ls.cycle_time.max_ns).c_str(), ls.realtime ? "" : " (not realtime)");
    }
    std::fflush(out);
  } while (o.watch && !stop_requested());
  return 0;
}

}  // namespace focrt::stack_tools
