// Launch: `focrt launch` as an object. run() validates the deployment (nothing starts from a bad file),
// starts iox-roudi unless one runs, then every process the deployment needs (plan_stack) in order, each
// one only after the previous one reported ready (its sd_notify READY=1, the signal its systemd unit waits
// for: focrt-motor-sim once its simulated buses exist, the RT processes once active); it watches them (a
// process that dies is reported; with stop_on_exit the stack stops), watches the RouDi it started (one that
// exits or wedges stops the stack), and on SIGTERM/SIGINT or after the duration stops them in reverse
// order, then RouDi, and removes what it created (its default log directory after a clean run). With demo
// it prints a live status line and a summary from the observer rings (StackProbe) and judges whether the
// leg tracked its trajectory. run() returns the exit status; summary() says what happened.
//
// Exit status: 0 clean; 1 a process could not be started, died, or did not report ready within
// ready_timeout_s; 2 a bad deployment or nothing could be started; 3 (demo) the leg did not track, no
// command was vetted, or the supervisor faulted; 4 the RouDi it started exited or wedged.
//
// What it does to the machine goes through LaunchHooks (the processes to start, RouDi, the stop request,
// where it prints), so tests can give it fake children and a fake RouDi. Not RT.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/rt/status.hpp"
#include "focrt/stack_tools/launcher.hpp"
#include "focrt/stack_tools/stack_probe.hpp"

namespace focrt::stack_tools {

struct LaunchOptions {
  std::string deployment_path;
  double duration_s = 0.0;  // 0 = until SIGTERM/SIGINT
  bool demo = false;        // live status line, summary, tracking verdict (exit 3 if not tracked)
  bool stop_on_exit = false;
  std::vector<std::string> bin_dirs;  // where to look for the binaries first (then next to focrt, $PATH)
  std::string log_dir;                // empty: /tmp/focrt-<robot>-<pid>, removed after a clean run
  std::string roudi_config;           // empty: roudi.toml beside the deployment, if there is one
  std::vector<std::string> motor_sim_args;
  double ready_timeout_s = 60.0;  // per process, from its start to its READY=1
};

// focrt launch's command line: the positional DEPLOYMENT.yaml and every option, into `o`.
void add_launch_options(cli::OptionParser& parser, LaunchOptions& o);

// The RouDi a launch starts (or finds running). The system one is ipc::RoudiProcess + ipc::RoudiWatchdog.
class RoudiControl {
 public:
  virtual ~RoudiControl() = default;
  virtual bool already_running() = 0;  // someone else's: used as it is, never stopped
  virtual rt::Status start(const std::string& config_file, const std::string& log_file) = 0;
  // The RouDi it started: "" while it serves; what is wrong once it does not (exited, wedged).
  virtual std::string check(std::int64_t now_ns) = 0;
  // Stops the RouDi it started (no-op otherwise).
  virtual rt::Status stop(std::chrono::milliseconds timeout) = 0;
};
std::unique_ptr<RoudiControl> system_roudi();

using StackPlanner =
    std::function<rt::Result<std::vector<ChildSpec>>(const config::Deployment&, const StackPlanOptions&)>;

struct LaunchHooks {
  StackPlanner plan;                     // default: plan_stack (every child with notify_ready)
  std::unique_ptr<RoudiControl> roudi;   // default: system_roudi()
  std::function<bool()> stop_requested;  // default: SIGTERM/SIGINT (run() installs the handlers)
  bool remove_stale_rings = true;        // observer rings a SIGKILLed writer of an older stack left
  std::FILE* out = stdout;               // status line, summary
  std::FILE* err = stderr;               // progress and problems, "focrt launch: ..."
  std::chrono::milliseconds poll_period{50};
};

struct LaunchedProcess {
  std::string name;
  pid_t pid = -1;
  bool ready = false;
  double ready_after_s = -1.0;  // from its start to its READY=1
  bool ended = false;           // exited or was killed (by itself or on the way out)
  bool clean_exit = false;      // exit status 0
  std::string exit;             // ProcessGroup::Exit::describe()
};

struct LaunchSummary {
  int exit_code = 0;
  std::string robot;
  std::string log_dir;
  bool log_dir_removed = false;
  std::string failure;  // the first thing that went wrong ("" when nothing did)
  bool roudi_started = false;
  bool roudi_failed = false;
  std::vector<LaunchedProcess> processes;  // start order
  std::vector<std::string> exit_lines;     // each RT process's "<name>: exit: ..." line from its log
  std::optional<ProbeSummary> probe;       // demo
  std::optional<bool> tracked;             // demo, Cartesian leg
};

class Launch {
 public:
  explicit Launch(LaunchOptions options, LaunchHooks hooks = {});
  ~Launch();
  Launch(const Launch&) = delete;
  Launch& operator=(const Launch&) = delete;

  // Runs the stack until stopped; returns the exit status (above). Call once.
  int run();
  const LaunchSummary& summary() const { return summary_; }

 private:
  int fail_before_start(const std::string& message);
  bool wait_ready(ProcessGroup& group, const ChildSpec& c, std::size_t index);
  void report_exits(const std::vector<ProcessGroup::Exit>& exits, const char* when);
  void print_status_line(StackProbe& probe, bool tty);
  int print_summary(const ProbeSummary& s, int status);
  bool stopping() const;

  LaunchOptions o_;
  LaunchHooks h_;
  LaunchSummary summary_;
  config::Deployment d_;
  std::string deployment_abs_;
  bool own_log_dir_ = false;
  std::vector<ChildSpec> plan_;
  bool roudi_watched_ = false;
  bool demo_line_open_ = false;  // a tty status line is on the screen: end it before another message
};

}  // namespace focrt::stack_tools
