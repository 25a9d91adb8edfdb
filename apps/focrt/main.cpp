// focrt: the command-line tool.
//   focrt launch DEPLOYMENT.yaml [--duration S] [--demo] [--bin-dir DIR] [--log-dir DIR]
//                                [--roudi-config FILE] [--stop-on-exit] [--motor-sim-arg ARG]...
//   focrt status [--deployment FILE | --robot NAME] [--watch]
//   focrt echo TOPIC [--count N] [--duration S] [DDS options]
//   focrt record FILE [--duration S] [DDS options]
//   focrt plot FILE [--out PREFIX] [--format png|svg]
// launch validates the deployment first (nothing starts from a bad file), starts iox-roudi unless one runs,
// then every process the deployment needs (stack_tools::plan_stack), reports any that dies, and on
// SIGTERM/SIGINT (or after --duration) stops them in reverse order and removes what it created (RouDi and its
// shared memory and socket, if it started it; its default log directory when everything ended cleanly).
// --demo adds the live status line and the summary of ./dev demo, and the exit status says whether the leg
// tracked its trajectory. A RouDi it started that wedges or exits stops the stack: exit 4
// (docs/host-stack.md, "Process death"). The logic lives in libs/robot (launcher, stack_probe) and
// libs/telemetry (tools).
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "focrt/config/deployment.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/robot/tracking.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/stack_tools/launcher.hpp"
#include "focrt/stack_tools/stack_probe.hpp"
#include "focrt/telemetry/tools.hpp"

namespace {

using namespace focrt;
namespace fs = std::filesystem;

void usage(std::FILE* f) {
  std::fprintf(
      f,
      "usage:\n"
      "  focrt launch DEPLOYMENT.yaml [--duration S] [--demo] [--bin-dir DIR] [--log-dir DIR]\n"
      "               [--roudi-config FILE] [--stop-on-exit] [--motor-sim-arg ARG]...\n"
      "      start RouDi (unless one runs) and every process of the deployment; stop all on\n"
      "      SIGTERM/SIGINT or after S seconds. --demo: live status line, summary, exit 0 only if\n"
      "      the leg tracked its trajectory. --stop-on-exit: stop everything when one process dies.\n"
      "  focrt status [--deployment FILE | --robot NAME] [--watch]\n"
      "      supervisor state, per-motor mode/fault/position, cycle rate, end-to-end latency\n"
      "  focrt echo TOPIC [--count N] [--duration S] [DDS options]   (telemetry must be enabled)\n"
      "  focrt record FILE [--duration S] [DDS options]\n"
      "  focrt plot FILE [--out PREFIX] [--format png|svg]\n"
      "  DDS options: --deployment FILE | --robot NAME --domain N --interface IF --peer ADDR ...\n");
}

bool take_value(std::vector<std::string>& args, const char* name, std::string* out) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == name && i + 1 < args.size()) {
      *out = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      return true;
    }
  }
  return false;
}

bool take_flag(std::vector<std::string>& args, const char* name) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == name) {
      args.erase(args.begin() + static_cast<long>(i));
      return true;
    }
  }
  return false;
}

bool stop_requested() {
  return rt::process_stop_flag().requested();
}

// ---------------------------------------------------------------------------------------------------------
// The exit lines the RT processes print (robot/loop_report.hpp), read back from their logs.
struct ExitLine {
  std::string process;
  long long loop_allocations = -1;
  std::string text;
};

std::vector<ExitLine> read_exit_lines(const std::string& log_dir,
                                      const std::vector<stack_tools::ChildSpec>& plan) {
  std::vector<ExitLine> lines;
  for (const auto& c : plan) {
    if (c.log_path.empty()) continue;
    std::ifstream f(c.log_path);
    std::string line;
    while (std::getline(f, line)) {
      const std::string tag = c.name + ": exit: ";
      if (line.rfind(tag, 0) != 0) continue;
      ExitLine e;
      e.process = c.name;
      e.text = line;
      const auto p = line.find("loop_allocations=");
      if (p != std::string::npos) e.loop_allocations = std::atoll(line.c_str() + p + 17);
      lines.push_back(e);
    }
  }
  (void)log_dir;
  return lines;
}

std::string fmt_us(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", static_cast<double>(ns) / 1000.0);
  return b;
}

void print_status_line(const config::Deployment& d, stack_tools::StackProbe& probe, bool tty) {
  const stack_tools::ProbeSummary& s = probe.summary();
  std::string q;
  const auto pos = probe.joint_positions();
  for (std::size_t i = 0; i < pos.size() && i < 4; ++i) {
    char b[64];
    std::snprintf(b, sizeof(b), "%s%s=%+.3f", i ? " " : "", d.motors[i].joint.c_str(), pos[i]);
    q += b;
  }
  if (pos.size() > 4) q += " ...";
  std::uint32_t faults = 0;
  for (std::size_t i = 0; i < s.last_states.motor_count && i < interfaces::kMaxMotors; ++i) {
    if (s.last_states.motors[i].fault != 0) ++faults;
  }
  const char* state = s.have_supervisor ? interfaces::supervisor_state_name(s.supervisor.state) : "-";
  const char* reason = s.have_supervisor && s.supervisor.fault_reason != interfaces::FaultReason::kNone
                           ? stack_tools::fault_reason_name(s.supervisor.fault_reason)
                           : "";
  std::fprintf(stdout, "%s%6.0f Hz  e2e p50 %s us p99 %s us  %s  faults %u  %s %s%s", tty ? "\r\033[K" : "",
               probe.recent_rate_hz(), fmt_us(s.e2e.percentile_ns(0.5)).c_str(),
               fmt_us(s.e2e.percentile_ns(0.99)).c_str(), q.c_str(), faults, state, reason, tty ? "" : "\n");
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------------------
int cmd_launch(std::vector<std::string> args) {
  std::string v;
  double duration_s = 0.0;
  if (take_value(args, "--duration", &v)) {
    char* end = nullptr;
    duration_s = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(duration_s) || duration_s < 0.0) {
      std::fprintf(stderr,
                   "focrt launch: --duration needs a number of seconds >= 0 (0 = until stopped), got '%s'\n",
                   v.c_str());
      return 2;
    }
  }
  const bool demo = take_flag(args, "--demo");
  const bool stop_on_exit = take_flag(args, "--stop-on-exit");
  std::vector<std::string> search_dirs;
  while (take_value(args, "--bin-dir", &v)) search_dirs.push_back(v);
  std::string log_dir;
  const bool own_log_dir = !take_value(args, "--log-dir", &log_dir);
  std::string roudi_config;
  take_value(args, "--roudi-config", &roudi_config);
  std::vector<std::string> sim_args;
  while (take_value(args, "--motor-sim-arg", &v)) sim_args.push_back(v);
  if (args.size() != 1 || args[0].empty() || args[0][0] == '-') {
    usage(stderr);
    return 2;
  }
  const std::string path = args[0];

  // 1. The deployment: every problem at once, and nothing starts from a bad file.
  auto dep = config::load_deployment(path);
  if (!dep) {
    std::fprintf(stderr, "%s\nfocrt launch: nothing started\n", dep.error().c_str());
    return 2;
  }
  const config::Deployment& d = *dep;
  search_dirs.push_back(stack_tools::self_directory());
  if (own_log_dir) {
    log_dir = "/tmp/focrt-" + d.robot + "-" + std::to_string(::getpid());
  }
  std::error_code ec;
  fs::create_directories(log_dir, ec);
  if (ec) {
    std::fprintf(stderr, "focrt launch: cannot create the log directory %s: %s\n", log_dir.c_str(),
                 ec.message().c_str());
    return 2;
  }
  stack_tools::StackPlanOptions po;
  po.deployment_path = fs::absolute(path).string();
  po.search_dirs = search_dirs;
  po.log_dir = log_dir;
  po.extra_args_motor_sim = sim_args;
  auto plan = stack_tools::plan_stack(d, po);
  if (!plan) {
    std::fprintf(stderr, "focrt launch: %s\nfocrt launch: nothing started\n", plan.error().c_str());
    if (own_log_dir) fs::remove_all(log_dir, ec);
    return 2;
  }
  if (roudi_config.empty()) {
    const fs::path next_to = fs::path(path).parent_path() / "roudi.toml";
    if (fs::exists(next_to)) roudi_config = next_to.string();
  }
  if (auto s = rt::install_stop_signal_handlers(); !s) {
    std::fprintf(stderr, "focrt launch: %s\n", s.message().c_str());
    return 2;
  }

  // 2. RouDi. Held by a function-local static so that an early return still stops it (at exit); the normal
  // path stops it in step 5, after every process.
  struct RoudiHolder {
    std::optional<ipc::RoudiProcess> process;
    ~RoudiHolder() {
      if (!process) return;
      if (auto s = process->stop(); !s)
        std::fprintf(stderr, "focrt launch: stopping RouDi: %s\n", s.message().c_str());
    }
  };
  static RoudiHolder roudi_holder;
  std::optional<ipc::RoudiProcess>& roudi = roudi_holder.process;
  if (ipc::roudi_running()) {
    std::fprintf(stderr, "focrt launch: using the RouDi that is already running\n");
  } else {
    ipc::RoudiProcess::Options ro;
    ro.config_file = roudi_config;
    ro.log_file = log_dir + "/iox-roudi.log";
    auto r = ipc::RoudiProcess::start(ro);
    if (!r) {
      std::fprintf(stderr, "focrt launch: cannot start RouDi: %s\nfocrt launch: nothing started\n",
                   r.error().c_str());
      return 2;
    }
    roudi.emplace(std::move(*r));
  }

  // 3. The processes, in order. Observer rings left by SIGKILLed writers of an earlier run go first (a
  // restarted writer would continue them; a fresh stack starts fresh ones).
  ipc::remove_stale_observer_rings(d.robot);
  stack_tools::ProcessGroup group;
  int status = 0;
  bool failed = false;
  for (const stack_tools::ChildSpec& c : *plan) {
    if (auto s = group.start(c); !s) {
      std::fprintf(stderr, "focrt launch: cannot start %s: %s\n", c.name.c_str(), s.message().c_str());
      failed = true;
      break;
    }
    std::fprintf(stderr, "focrt launch: started %s (pid %d)\n", c.name.c_str(),
                 static_cast<int>(group.pid_of(c.name)));
    // The simulated bus must exist before the transport opens it; the others connect in any order.
    std::this_thread::sleep_for(std::chrono::milliseconds(c.name == "focrt-motor-sim" ? 300 : 50));
    for (const auto& e : group.reap()) {
      std::fprintf(stderr, "focrt launch: %s during start-up (log: %s/%s.log)\n", e.describe().c_str(),
                   log_dir.c_str(), e.name.c_str());
      failed = true;
    }
    if (failed) break;
  }
  std::fprintf(stderr, "focrt launch: %s: %zu processes started, logs in %s\n", d.robot.c_str(),
               group.children().size(), log_dir.c_str());
  if (!failed && d.telemetry.enabled) {
    std::fprintf(stderr,
                 "focrt launch: telemetry on DDS domain %d; from another terminal:\n"
                 "  focrt echo motor_states --deployment %s\n"
                 "  focrt echo supervisor_status --deployment %s\n",
                 d.telemetry.domain_id, po.deployment_path.c_str(), po.deployment_path.c_str());
  }

  // 4. Watch (from the observer rings: the probe holds no iceoryx port, so it needs no runtime).
  std::optional<stack_tools::StackProbe> probe;
  if (!failed && demo) {
    auto p = stack_tools::StackProbe::create(d);
    if (!p) {
      std::fprintf(stderr, "focrt launch: %s\n", p.error().c_str());
      failed = true;
    } else {
      probe.emplace(std::move(*p));
    }
  }
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  const std::int64_t t0 = rt::now_ns();
  std::int64_t next_line = t0;
  bool died = false;
  // A RouDi that exits or wedges (a process SIGKILLed while holding a port lock; docs/host-stack.md,
  // "Process death") cannot be repaired while the stack runs: stop everything and say so (exit 4).
  std::optional<ipc::RoudiWatchdog> roudi_watch;
  if (roudi) roudi_watch.emplace(roudi->pid());
  bool roudi_failed = false;
  while (!failed && !stop_requested()) {
    const std::int64_t now = rt::now_ns();
    if (duration_s > 0.0 && now - t0 >= static_cast<std::int64_t>(duration_s * 1e9)) break;
    if (roudi_watch) {
      if (const std::string w = roudi_watch->poll(now); !w.empty()) {
        std::fprintf(stderr, "%sfocrt launch: %s; stopping the stack\n", tty && demo ? "\n" : "", w.c_str());
        roudi_failed = true;
        break;
      }
    }
    for (const auto& e : group.reap()) {
      std::fprintf(stderr, "%sfocrt launch: %s (log: %s/%s.log)\n", tty && demo ? "\n" : "",
                   e.describe().c_str(), log_dir.c_str(), e.name.c_str());
      died = true;
    }
    if (died && stop_on_exit) break;
    if (!group.any_running()) break;
    if (probe) {
      probe->poll();
      if (now >= next_line) {
        next_line = now + (tty ? 200'000'000 : 1'000'000'000);
        print_status_line(d, *probe, tty);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (probe) probe->poll();
  if (tty && demo) std::fprintf(stdout, "\n");

  // A wedged RouDi would hold every process in its iceoryx deregistration until SIGKILL: end it first.
  if (roudi_failed && roudi) {
    if (auto s = roudi->stop(std::chrono::milliseconds(200)); !s)
      std::fprintf(stderr, "focrt launch: stopping RouDi: %s\n", s.message().c_str());
    roudi.reset();
  }
  // 5. Stop in reverse order, then RouDi.
  for (const auto& e : group.stop_all()) {
    const bool clean = WIFEXITED(e.wait_status) && WEXITSTATUS(e.wait_status) == 0;
    if (!clean) {
      std::fprintf(stderr, "focrt launch: %s\n", e.describe().c_str());
      died = true;
    }
  }
  std::optional<stack_tools::ProbeSummary> summary;
  if (probe) summary = probe->summary();
  probe.reset();
  const auto exits = read_exit_lines(log_dir, *plan);
  if (roudi) {
    if (auto s = roudi->stop(); !s)
      std::fprintf(stderr, "focrt launch: stopping RouDi: %s\n", s.message().c_str());
    roudi.reset();
  }
  std::fprintf(stderr, "focrt launch: stopped\n");
  if (failed) status = 1;
  if (died && status == 0) status = 1;
  if (roudi_failed) status = 4;

  if (summary) {
    const stack_tools::ProbeSummary& s = *summary;
    std::uint64_t overruns = 0, cycles = 0;
    for (const auto& ls : s.loop_stats) {
      overruns += ls.overruns;
      if (std::string(ls.process.data()) == "focrt-can-transport") cycles = ls.cycles;
    }
    std::printf("summary: %s\n", d.robot.c_str());
    std::printf("  cycles            %llu MotorStates (%.1f Hz), transport loop cycles %llu\n",
                static_cast<unsigned long long>(s.states), s.cycle_rate_hz,
                static_cast<unsigned long long>(cycles));
    std::printf("  overruns          %llu (all RT processes)\n", static_cast<unsigned long long>(overruns));
    for (const auto& ls : s.loop_stats) {
      std::printf("    %-20s cycles %llu overruns %llu deadline misses %llu realtime %d\n", ls.process.data(),
                  static_cast<unsigned long long>(ls.cycles), static_cast<unsigned long long>(ls.overruns),
                  static_cast<unsigned long long>(ls.deadline_misses), ls.realtime);
    }
    std::printf("  end-to-end        p50 %s us  p99 %s us  max %s us  (%llu vetted cycles)\n",
                fmt_us(s.e2e.percentile_ns(0.5)).c_str(), fmt_us(s.e2e.percentile_ns(0.99)).c_str(),
                fmt_us(s.e2e.max_ns()).c_str(), static_cast<unsigned long long>(s.vetted));
    const bool cartesian = d.controller.type == config::ControllerType::kCartesian;
    bool tracked = true;
    if (cartesian) {
      const robot::TrackingTolerance tol = robot::leg_tracking_tolerance(d);
      tracked = s.tracking_samples > 0 && s.tracking_rms_m <= tol.rms_m && s.tracking_max_m <= tol.max_m;
      std::printf(
          "  foot tracking     RMS %.2f mm, max %.2f mm over %llu samples (tolerance RMS %.2f mm, max %.2f "
          "mm)"
          " -> %s\n",
          s.tracking_rms_m * 1e3, s.tracking_max_m * 1e3, static_cast<unsigned long long>(s.tracking_samples),
          tol.rms_m * 1e3, tol.max_m * 1e3, tracked ? "tracked" : "NOT TRACKED");
    }
    for (const auto& e : exits) std::printf("  %s\n", e.text.c_str());
    if (s.have_supervisor && s.supervisor.fault_reason != interfaces::FaultReason::kNone &&
        s.supervisor.fault_reason != interfaces::FaultReason::kShutdown) {
      std::printf("  supervisor fault: %s (motor %u, code %u)\n",
                  stack_tools::fault_reason_name(s.supervisor.fault_reason), s.supervisor.faulted_motor_id,
                  s.supervisor.fault_code);
      tracked = false;
    }
    if (!tracked || s.vetted == 0) status = status ? status : 3;
  }
  if (status == 0 && own_log_dir) fs::remove_all(log_dir, ec);
  return status;
}

// ---------------------------------------------------------------------------------------------------------
int cmd_status(std::vector<std::string> args) {
  std::string path, robot_name;
  take_value(args, "--deployment", &path);
  take_value(args, "--robot", &robot_name);
  const bool watch = take_flag(args, "--watch");
  if (!args.empty() || (path.empty() && robot_name.empty())) {
    usage(stderr);
    return 2;
  }
  config::Deployment d;
  if (!path.empty()) {
    auto dep = config::load_deployment(path);
    if (!dep) {
      std::fprintf(stderr, "%s\n", dep.error().c_str());
      return 2;
    }
    d = *dep;
  } else {
    d.robot = robot_name;
  }
  if (!ipc::roudi_running()) {
    std::fprintf(stderr, "focrt status: %s\n", ipc::roudi_not_running_message().c_str());
    return 1;
  }
  if (auto s = rt::install_stop_signal_handlers(); !s) return 1;
  auto p = stack_tools::StackProbe::create(d);
  if (!p) {
    std::fprintf(stderr, "focrt status: %s\n", p.error().c_str());
    return 1;
  }
  do {
    for (int i = 0; i < 10 && !stop_requested(); ++i) {
      p->poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    p->poll();
    const stack_tools::ProbeSummary& s = p->summary();
    if (s.states == 0) {
      std::printf("robot %s: no MotorStates in 0.5 s (is the stack running?)\n", d.robot.c_str());
    } else {
      std::printf("robot %s: %.0f Hz, end-to-end p50 %s us p99 %s us max %s us\n", d.robot.c_str(),
                  p->recent_rate_hz(), fmt_us(s.e2e.percentile_ns(0.5)).c_str(),
                  fmt_us(s.e2e.percentile_ns(0.99)).c_str(), fmt_us(s.e2e.max_ns()).c_str());
    }
    if (s.have_supervisor) {
      std::printf(
          "supervisor: %s, safe action %s, fault %s (motor %u, code %u), heartbeat age %.1f ms, %llu "
          "commands "
          "limited\n",
          interfaces::supervisor_state_name(s.supervisor.state),
          s.supervisor.safe_action == interfaces::SafeAction::kDamp ? "damp" : "stop",
          stack_tools::fault_reason_name(s.supervisor.fault_reason), s.supervisor.faulted_motor_id,
          s.supervisor.fault_code, static_cast<double>(s.supervisor.last_heartbeat_age_ns) * 1e-6,
          static_cast<unsigned long long>(s.supervisor.commands_limited));
      const auto& sv = s.supervisor;
      if (sv.setpoints_vetted != 0 || sv.setpoints_rejected != 0) {
        static const char* const kFields[] = {"none", "position", "velocity", "feed-forward torque"};
        const auto f = static_cast<unsigned>(sv.last_setpoint_clamp_field);
        std::printf(
            "setpoints: %llu vetted, %llu clamped, %llu rejected; last clamp motor %u %s %+.4f -> %+.4f\n",
            static_cast<unsigned long long>(sv.setpoints_vetted),
            static_cast<unsigned long long>(sv.setpoints_clamped),
            static_cast<unsigned long long>(sv.setpoints_rejected), sv.last_setpoint_clamp_motor_id,
            f < 4 ? kFields[f] : "?", sv.last_setpoint_clamp_requested, sv.last_setpoint_clamp_applied);
      }
    } else {
      std::printf("supervisor: no status\n");
    }
    const auto& ms = s.last_states;
    for (std::size_t i = 0; i < ms.motor_count && i < interfaces::kMaxMotors; ++i) {
      const auto& m = ms.motors[i];
      const config::MotorConfig* mc = d.find_motor(m.id);
      std::printf(
          "  motor %3u %-12s mode %2u fault %3u %s pos %+8.4f rad vel %+8.3f rad/s torque %+7.3f Nm "
          "T %5.1f C\n",
          m.id, mc ? mc->joint.c_str() : "?", static_cast<unsigned>(m.mode), m.fault,
          m.stale ? "STALE" : "ok   ", m.position_rad, m.velocity_rad_s, m.torque_Nm, m.motor_temp_C);
    }
    for (const auto& ls : s.loop_stats) {
      std::printf("  %-20s pid %u cycles %llu overruns %llu cycle p99 %s us max %s us%s\n", ls.process.data(),
                  ls.pid, static_cast<unsigned long long>(ls.cycles),
                  static_cast<unsigned long long>(ls.overruns), fmt_us(ls.cycle_time.p99_ns).c_str(),
                  fmt_us(ls.cycle_time.max_ns).c_str(), ls.realtime ? "" : " (not realtime)");
    }
    std::fflush(stdout);
  } while (watch && !stop_requested());
  return 0;
}

// ---------------------------------------------------------------------------------------------------------
int cmd_telemetry(const std::string& which, std::vector<std::string> args) {
  namespace ft = focrt::telemetry;
  const ft::Tool tool = which == "echo"     ? ft::Tool::kEcho
                        : which == "record" ? ft::Tool::kRecord
                                            : ft::Tool::kPlot;
  ft::ToolArgs a;
  std::string error;
  if (!ft::parse_tool_args(tool, std::move(args), a, &error)) {
    std::fprintf(stderr, "focrt %s: %s\n%s", which.c_str(), error.c_str(),
                 ft::tool_usage(tool, "focrt " + which).c_str());
    return 2;
  }
  if (a.help) {
    std::fputs(ft::tool_usage(tool, "focrt " + which).c_str(), stdout);
    return 0;
  }
  (void)rt::install_stop_signal_handlers();
  return ft::run_tool(tool, a, stop_requested);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  if (cmd == "launch") return cmd_launch(args);
  if (cmd == "status") return cmd_status(args);
  if (cmd == "echo" || cmd == "record" || cmd == "plot") return cmd_telemetry(cmd, args);
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  std::fprintf(stderr, "focrt: unknown command '%s'\n", cmd.c_str());
  usage(stderr);
  return 2;
}
