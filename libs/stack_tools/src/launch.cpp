#include "focrt/stack_tools/launch.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/robot/tracking.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/stop_signal.hpp"

namespace focrt::stack_tools {
namespace {

namespace fs = std::filesystem;

std::string fmt_us(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", static_cast<double>(ns) / 1000.0);
  return b;
}

std::string fmt_s(double s) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", s);
  return b;
}

bool clean(int wait_status) {
  return WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0;
}

class SystemRoudi final : public RoudiControl {
 public:
  bool already_running() override { return ipc::roudi_running(); }
  rt::Status start(const std::string& config_file, const std::string& log_file) override {
    ipc::RoudiProcess::Options ro;
    ro.config_file = config_file;
    ro.log_file = log_file;
    auto r = ipc::RoudiProcess::start(ro);
    if (!r) return rt::Status::failure(r.error());
    process_.emplace(std::move(*r));
    watchdog_.emplace(process_->pid());
    return rt::Status::success();
  }
  std::string check(std::int64_t now_ns) override { return watchdog_ ? watchdog_->poll(now_ns) : ""; }
  rt::Status stop(std::chrono::milliseconds timeout) override {
    watchdog_.reset();
    if (!process_) return rt::Status::success();
    auto s = process_->stop(timeout);
    process_.reset();
    return s;
  }
  ~SystemRoudi() override { (void)stop(std::chrono::milliseconds(5000)); }

 private:
  std::optional<ipc::RoudiProcess> process_;
  std::optional<ipc::RoudiWatchdog> watchdog_;
};

}  // namespace

std::unique_ptr<RoudiControl> system_roudi() {
  return std::make_unique<SystemRoudi>();
}

void add_launch_options(cli::OptionParser& p, LaunchOptions& o) {
  p.positional(&o.deployment_path, "DEPLOYMENT.yaml", true)
      .add_duration(&o.duration_s, "stop everything after S seconds (default 0: until SIGTERM/SIGINT)")
      .add_flag("--demo", &o.demo,
                "live status line and summary; exit 0 only if the leg tracked its trajectory")
      .add_flag("--stop-on-exit", &o.stop_on_exit, "stop everything when one process dies")
      .add_strings("--bin-dir", "DIR", &o.bin_dirs,
                   "look for the focrt binaries in DIR first (repeatable; then beside focrt, $PATH)")
      .add_string("--log-dir", "DIR", &o.log_dir,
                  "one <process>.log per process (default /tmp/focrt-<robot>-<pid>, removed after a\n"
                  "clean run)")
      .add_string("--roudi-config", "FILE", &o.roudi_config,
                  "iox-roudi's config when it starts one (default: roudi.toml beside the deployment)")
      .add_strings("--motor-sim-arg", "ARG", &o.motor_sim_args, "pass ARG to focrt-motor-sim (repeatable)")
      .add_double("--ready-timeout", "S", &o.ready_timeout_s,
                  "wait at most S seconds for each process to report ready (default 60)",
                  cli::Range::above(0.0));
}

Launch::Launch(LaunchOptions options, LaunchHooks hooks) : o_(std::move(options)), h_(std::move(hooks)) {
  if (!h_.plan) h_.plan = plan_stack;
  if (!h_.roudi) h_.roudi = system_roudi();
  if (h_.out == nullptr) h_.out = stdout;
  if (h_.err == nullptr) h_.err = stderr;
}

Launch::~Launch() = default;

bool Launch::stopping() const {
  return h_.stop_requested ? h_.stop_requested() : rt::process_stop_flag().requested();
}

int Launch::fail_before_start(const std::string& message) {
  std::fprintf(h_.err, "%s\nfocrt launch: nothing started\n", message.c_str());
  summary_.failure = message;
  summary_.exit_code = 2;
  return 2;
}

void Launch::report_exits(const std::vector<ProcessGroup::Exit>& exits, const char* when) {
  for (const auto& e : exits) {
    const std::string what = e.describe() + when;
    std::fprintf(h_.err, "%sfocrt launch: %s (log: %s/%s.log)\n", demo_line_open_ ? "\n" : "", what.c_str(),
                 summary_.log_dir.c_str(), e.name.c_str());
    demo_line_open_ = false;
    if (summary_.failure.empty()) summary_.failure = what;
    for (auto& p : summary_.processes) {
      if (p.name == e.name && p.pid == e.pid) {
        p.ended = true;
        p.clean_exit = clean(e.wait_status);
        p.exit = e.describe();
      }
    }
  }
}

// Waits for child `index` (just started) to report ready, to die, or for the timeout; a stop request or
// a failing RouDi ends the wait too. Returns whether start-up may go on.
bool Launch::wait_ready(ProcessGroup& group, const ChildSpec& c, std::size_t index) {
  LaunchedProcess& p = summary_.processes[index];
  const std::int64_t t0 = rt::now_ns();
  const auto timeout_ns = static_cast<std::int64_t>(o_.ready_timeout_s * 1e9);
  const auto step = std::min(h_.poll_period, std::chrono::milliseconds(10));
  while (true) {
    for (const auto& name : group.poll_ready()) {
      for (auto& q : summary_.processes) {
        if (q.name == name && !q.ready) {
          q.ready = true;
          q.ready_after_s = static_cast<double>(rt::now_ns() - t0) * 1e-9;
        }
      }
    }
    const auto exits = group.reap();
    if (!exits.empty()) {
      report_exits(exits, " during start-up");
      return false;
    }
    if (!c.notify_ready || p.ready) {
      if (c.notify_ready)
        std::fprintf(h_.err, "focrt launch: %s ready after %s s\n", c.name.c_str(),
                     fmt_s(p.ready_after_s).c_str());
      return true;
    }
    const std::int64_t now = rt::now_ns();
    if (roudi_watched_) {
      if (const std::string w = h_.roudi->check(now); !w.empty()) {
        std::fprintf(h_.err, "focrt launch: %s; stopping the stack\n", w.c_str());
        summary_.roudi_failed = true;
        if (summary_.failure.empty()) summary_.failure = w;
        return false;
      }
    }
    if (now - t0 >= timeout_ns) {
      char secs[32];
      std::snprintf(secs, sizeof(secs), "%g", o_.ready_timeout_s);
      const std::string what =
          c.name + " (pid " + std::to_string(p.pid) + ") did not report ready within " + secs + " s";
      std::fprintf(h_.err, "focrt launch: %s (log: %s/%s.log)\n", what.c_str(), summary_.log_dir.c_str(),
                   c.name.c_str());
      if (summary_.failure.empty()) summary_.failure = what;
      return false;
    }
    if (stopping()) return false;
    std::this_thread::sleep_for(step);
  }
}

void Launch::print_status_line(StackProbe& probe, bool tty) {
  const ProbeSummary& s = probe.summary();
  std::string q;
  const auto pos = probe.joint_positions();
  for (std::size_t i = 0; i < pos.size() && i < 4; ++i) {
    char b[64];
    std::snprintf(b, sizeof(b), "%s%s=%+.3f", i ? " " : "", d_.motors[i].joint.c_str(), pos[i]);
    q += b;
  }
  if (pos.size() > 4) q += " ...";
  std::uint32_t faults = 0;
  for (std::size_t i = 0; i < s.last_states.motor_count && i < interfaces::kMaxMotors; ++i) {
    if (s.last_states.motors[i].fault != 0) ++faults;
  }
  const char* state = s.have_supervisor ? interfaces::supervisor_state_name(s.supervisor.state) : "-";
  const char* reason = s.have_supervisor && s.supervisor.fault_reason != interfaces::FaultReason::kNone
                           ? fault_reason_name(s.supervisor.fault_reason)
                           : "";
  std::fprintf(h_.out, "%s%6.0f Hz  e2e p50 %s us p99 %s us  %s  faults %u  %s %s%s", tty ? "\r\033[K" : "",
               probe.recent_rate_hz(), fmt_us(s.e2e.percentile_ns(0.5)).c_str(),
               fmt_us(s.e2e.percentile_ns(0.99)).c_str(), q.c_str(), faults, state, reason, tty ? "" : "\n");
  std::fflush(h_.out);
  demo_line_open_ = tty;
}

int Launch::print_summary(const ProbeSummary& s, int status) {
  std::FILE* out = h_.out;
  std::uint64_t overruns = 0, cycles = 0;
  for (const auto& ls : s.loop_stats) {
    overruns += ls.overruns;
    if (std::string(ls.process.data()) == "focrt-can-transport") cycles = ls.cycles;
  }
  std::fprintf(out, "summary: %s\n", d_.robot.c_str());
  std::fprintf(out, "  cycles            %llu MotorStates (%.1f Hz), transport loop cycles %llu\n",
               static_cast<unsigned long long>(s.states), s.cycle_rate_hz,
               static_cast<unsigned long long>(cycles));
  std::fprintf(out, "  overruns          %llu (all RT processes)\n",
               static_cast<unsigned long long>(overruns));
  for (const auto& ls : s.loop_stats) {
    std::fprintf(out, "    %-20s cycles %llu overruns %llu deadline misses %llu realtime %d\n",
                 ls.process.data(), static_cast<unsigned long long>(ls.cycles),
                 static_cast<unsigned long long>(ls.overruns),
                 static_cast<unsigned long long>(ls.deadline_misses), ls.realtime);
  }
  std::fprintf(out, "  end-to-end        p50 %s us  p99 %s us  max %s us  (%llu vetted cycles)\n",
               fmt_us(s.e2e.percentile_ns(0.5)).c_str(), fmt_us(s.e2e.percentile_ns(0.99)).c_str(),
               fmt_us(s.e2e.max_ns()).c_str(), static_cast<unsigned long long>(s.vetted));
  bool tracked = true;
  if (d_.controller.type == config::ControllerType::kCartesian) {
    const robot::TrackingTolerance tol = robot::leg_tracking_tolerance(d_);
    tracked = s.tracking_samples > 0 && s.tracking_rms_m <= tol.rms_m && s.tracking_max_m <= tol.max_m;
    std::fprintf(out,
                 "  foot tracking     RMS %.2f mm, max %.2f mm over %llu samples (tolerance RMS %.2f mm, max "
                 "%.2f mm) -> %s\n",
                 s.tracking_rms_m * 1e3, s.tracking_max_m * 1e3,
                 static_cast<unsigned long long>(s.tracking_samples), tol.rms_m * 1e3, tol.max_m * 1e3,
                 tracked ? "tracked" : "NOT TRACKED");
    summary_.tracked = tracked;
  }
  for (const auto& e : summary_.exit_lines) std::fprintf(out, "  %s\n", e.c_str());
  if (s.have_supervisor && s.supervisor.fault_reason != interfaces::FaultReason::kNone &&
      s.supervisor.fault_reason != interfaces::FaultReason::kShutdown) {
    std::fprintf(out, "  supervisor fault: %s (motor %u, code %u)\n",
                 fault_reason_name(s.supervisor.fault_reason), s.supervisor.faulted_motor_id,
                 s.supervisor.fault_code);
    tracked = false;
  }
  if ((!tracked || s.vetted == 0) && status == 0) {
    if (summary_.failure.empty())
      summary_.failure = s.vetted == 0 ? "no command was vetted" : "the leg did not track its trajectory";
    return 3;
  }
  return status;
}

int Launch::run() {
  summary_ = LaunchSummary{};
  // 1. The deployment: every problem at once, and nothing starts from a bad file.
  auto dep = config::load_deployment(o_.deployment_path);
  if (!dep) return fail_before_start(dep.error());
  d_ = *dep;
  summary_.robot = d_.robot;
  std::vector<std::string> search_dirs = o_.bin_dirs;
  search_dirs.push_back(self_directory());
  own_log_dir_ = o_.log_dir.empty();
  summary_.log_dir = own_log_dir_ ? "/tmp/focrt-" + d_.robot + "-" + std::to_string(::getpid()) : o_.log_dir;
  std::error_code ec;
  fs::create_directories(summary_.log_dir, ec);
  if (ec) {
    std::fprintf(h_.err, "focrt launch: cannot create the log directory %s: %s\n", summary_.log_dir.c_str(),
                 ec.message().c_str());
    summary_.failure = "cannot create the log directory " + summary_.log_dir;
    summary_.exit_code = 2;
    return 2;
  }
  StackPlanOptions po;
  deployment_abs_ = fs::absolute(o_.deployment_path).string();
  po.deployment_path = deployment_abs_;
  po.search_dirs = search_dirs;
  po.log_dir = summary_.log_dir;
  po.extra_args_motor_sim = o_.motor_sim_args;
  auto plan = h_.plan(d_, po);
  if (!plan) {
    if (own_log_dir_) fs::remove_all(summary_.log_dir, ec);
    return fail_before_start("focrt launch: " + plan.error());
  }
  plan_ = std::move(*plan);
  std::string roudi_config = o_.roudi_config;
  if (roudi_config.empty()) {
    const fs::path next_to = fs::path(o_.deployment_path).parent_path() / "roudi.toml";
    if (fs::exists(next_to)) roudi_config = next_to.string();
  }
  if (!h_.stop_requested) {
    if (auto s = rt::install_stop_signal_handlers(); !s)
      return fail_before_start("focrt launch: " + s.message());
  }

  // 2. RouDi: someone else's is used as it is; one started here is watched, and stopped last.
  if (h_.roudi->already_running()) {
    std::fprintf(h_.err, "focrt launch: using the RouDi that is already running\n");
  } else {
    if (auto s = h_.roudi->start(roudi_config, summary_.log_dir + "/iox-roudi.log"); !s)
      return fail_before_start("focrt launch: cannot start RouDi: " + s.message());
    summary_.roudi_started = true;
    roudi_watched_ = true;
  }

  // 3. The processes, in order, each after the previous one reported ready. Observer rings left by
  // SIGKILLed writers of a stack started before this one go first (a restarted writer would continue them).
  if (h_.remove_stale_rings) ipc::remove_stale_observer_rings(d_.robot);
  ProcessGroup group;
  bool failed = false;
  for (const ChildSpec& c : plan_) {
    if (auto s = group.start(c); !s) {
      const std::string what = "cannot start " + c.name + ": " + s.message();
      std::fprintf(h_.err, "focrt launch: %s\n", what.c_str());
      summary_.failure = what;
      failed = true;
      break;
    }
    LaunchedProcess started;
    started.name = c.name;
    started.pid = group.pid_of(c.name);
    summary_.processes.push_back(started);
    std::fprintf(h_.err, "focrt launch: started %s (pid %d)\n", c.name.c_str(),
                 static_cast<int>(group.pid_of(c.name)));
    if (!wait_ready(group, c, summary_.processes.size() - 1)) {
      failed = true;
      break;
    }
  }
  const bool stopped_during_startup = failed && summary_.failure.empty();  // a stop request, not a fault
  if (stopped_during_startup) failed = false;
  std::fprintf(h_.err, "focrt launch: %s: %zu processes started, logs in %s\n", d_.robot.c_str(),
               group.children().size(), summary_.log_dir.c_str());
  if (!failed && !stopped_during_startup && d_.telemetry.enabled) {
    std::fprintf(h_.err,
                 "focrt launch: telemetry on DDS domain %d; from another terminal:\n"
                 "  focrt echo motor_states --deployment %s\n"
                 "  focrt echo supervisor_status --deployment %s\n",
                 d_.telemetry.domain_id, deployment_abs_.c_str(), deployment_abs_.c_str());
  }

  // 4. Watch (from the observer rings: the probe holds no iceoryx port, so it needs no runtime).
  std::optional<StackProbe> probe;
  if (!failed && !summary_.roudi_failed && o_.demo) {
    auto p = StackProbe::create(d_);
    if (!p) {
      std::fprintf(h_.err, "focrt launch: %s\n", p.error().c_str());
      summary_.failure = p.error();
      failed = true;
    } else {
      probe.emplace(std::move(*p));
    }
  }
  const bool tty = ::isatty(::fileno(h_.out)) != 0;
  const std::int64_t t0 = rt::now_ns();
  std::int64_t next_line = t0;
  bool died = false;
  while (!failed && !summary_.roudi_failed && !stopped_during_startup && !stopping()) {
    const std::int64_t now = rt::now_ns();
    if (o_.duration_s > 0.0 && now - t0 >= static_cast<std::int64_t>(o_.duration_s * 1e9)) break;
    // A RouDi that exits or wedges (a process SIGKILLed while holding a port lock; docs/host-stack.md,
    // "Process death") cannot be repaired while the stack runs: stop everything and say so (exit 4).
    if (roudi_watched_) {
      if (const std::string w = h_.roudi->check(now); !w.empty()) {
        std::fprintf(h_.err, "%sfocrt launch: %s; stopping the stack\n", demo_line_open_ ? "\n" : "",
                     w.c_str());
        demo_line_open_ = false;
        summary_.roudi_failed = true;
        if (summary_.failure.empty()) summary_.failure = w;
        break;
      }
    }
    const auto exits = group.reap();
    if (!exits.empty()) {
      report_exits(exits, "");
      died = true;
    }
    if (died && o_.stop_on_exit) break;
    if (!group.any_running()) break;
    if (probe) {
      probe->poll();
      if (now >= next_line) {
        next_line = now + (tty ? 200'000'000 : 1'000'000'000);
        print_status_line(*probe, tty);
      }
    }
    std::this_thread::sleep_for(h_.poll_period);
  }
  if (probe) probe->poll();
  if (demo_line_open_) std::fprintf(h_.out, "\n");
  demo_line_open_ = false;

  // 5. Stop in reverse order, then RouDi. A wedged RouDi would hold every process in its iceoryx
  // deregistration until SIGKILL: it goes first.
  if (summary_.roudi_failed) {
    if (auto s = h_.roudi->stop(std::chrono::milliseconds(200)); !s)
      std::fprintf(h_.err, "focrt launch: stopping RouDi: %s\n", s.message().c_str());
    roudi_watched_ = false;
  }
  for (const auto& e : group.stop_all()) {
    for (auto& p : summary_.processes) {
      if (p.name == e.name && p.pid == e.pid) {
        p.ended = true;
        p.clean_exit = clean(e.wait_status);
        p.exit = e.describe();
      }
    }
    if (!clean(e.wait_status)) {
      std::fprintf(h_.err, "focrt launch: %s\n", e.describe().c_str());
      if (summary_.failure.empty()) summary_.failure = e.describe();
      died = true;
    }
  }
  if (probe) summary_.probe = probe->summary();
  probe.reset();
  // The exit lines the RT processes print (loop_report.hpp), read back from their logs.
  for (const auto& c : plan_) {
    if (c.log_path.empty()) continue;
    std::ifstream f(c.log_path);
    std::string line;
    const std::string tag = c.name + ": exit: ";
    while (std::getline(f, line)) {
      if (line.rfind(tag, 0) == 0) summary_.exit_lines.push_back(line);
    }
  }
  if (roudi_watched_ || summary_.roudi_started) {
    if (auto s = h_.roudi->stop(std::chrono::milliseconds(5000)); !s)
      std::fprintf(h_.err, "focrt launch: stopping RouDi: %s\n", s.message().c_str());
    roudi_watched_ = false;
  }
  std::fprintf(h_.err, "focrt launch: stopped\n");
  int status = 0;
  if (failed || died) status = 1;
  if (summary_.roudi_failed) status = 4;
  if (summary_.probe) status = print_summary(*summary_.probe, status);
  if (status == 0 && own_log_dir_) {
    fs::remove_all(summary_.log_dir, ec);
    summary_.log_dir_removed = !ec;
  }
  summary_.exit_code = status;
  return status;
}

}  // namespace focrt::stack_tools
