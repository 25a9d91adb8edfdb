// Process supervision for `focrt launch`: which processes a deployment needs (plan_stack), where their
// binaries are (find_executable), and a ProcessGroup that starts them in order, reports one that dies, and
// stops them in reverse order (SIGTERM, then SIGKILL after a timeout). Children run in their own process
// group (a terminal's Ctrl-C reaches only the launcher, which then stops them in order) and get SIGTERM if
// the launcher itself dies (PR_SET_PDEATHSIG), so a killed launcher never leaves a stack behind. A child
// started with notify_ready gets its own sd_notify(3) socket (NOTIFY_SOCKET, an abstract unix datagram
// socket), the one a Type=notify systemd unit gets: the READY=1 it sends there (rt::SystemdNotifier, once
// the process is active) is what poll_ready() reports, so a launcher waits on each process's own readiness
// instead of sleeping. Not RT.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "focrt/config/deployment.hpp"
#include "focrt/rt/status.hpp"

namespace focrt::stack_tools {

struct ChildSpec {
  std::string name;        // focrt-can-transport, ...
  std::string executable;  // absolute path
  std::vector<std::string> args;
  std::string log_path;                                  // stdout + stderr; empty = inherit the launcher's
  std::vector<std::pair<std::string, std::string>> env;  // replace inherited variables of the same name
  bool notify_ready = false;  // give it a NOTIFY_SOCKET and report its READY=1 (poll_ready)
};

// The focrt process names a deployment needs, in start order: motor-sim (when a bus is simulated), transport,
// supervisor, impedance, telemetry (when telemetry.enabled).
std::vector<std::string> stack_process_names(const config::Deployment& d);

// Finds a focrt binary: `dir/name`, then `dir/../name/name` (the build tree's apps/<name>/<name> next to
// apps/focrt/focrt), for each dir in search_dirs, then $PATH. Empty when not found.
std::string find_executable(const std::string& name, const std::vector<std::string>& search_dirs);
// The directory of the running executable (/proc/self/exe).
std::string self_directory();

struct StackPlanOptions {
  std::string deployment_path;
  std::vector<std::string> search_dirs;
  std::string log_dir;  // one <name>.log per process; empty = inherit stdout/stderr
  std::vector<std::string> extra_args_motor_sim;
};
rt::Result<std::vector<ChildSpec>> plan_stack(const config::Deployment& d, const StackPlanOptions& options);

class ProcessGroup {
 public:
  struct Exit {
    std::string name;
    pid_t pid = -1;
    int wait_status = 0;           // waitpid status
    std::string describe() const;  // "focrt-impedance (pid 123) exited with status 1" / "killed by SIGKILL"
  };
  struct Child {
    ChildSpec spec;
    pid_t pid = -1;
    bool running = false;
    int wait_status = 0;
    bool ready = false;  // sent READY=1 (a child without notify_ready never is)
    int notify_fd = -1;  // its NOTIFY_SOCKET, while it runs
  };

  ProcessGroup() = default;
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  ~ProcessGroup();

  rt::Status start(const ChildSpec& spec);
  // Non-blocking: children that ended since the last call.
  std::vector<Exit> reap();
  // Non-blocking: names of the children that sent READY=1 since the last call (each once).
  std::vector<std::string> poll_ready();
  // Reverse start order: SIGTERM, wait up to `timeout` each, then SIGKILL. Returns the exits it saw.
  std::vector<Exit> stop_all(std::chrono::milliseconds timeout = std::chrono::milliseconds(3000));
  // Every child started, in start order (running or not).
  const std::vector<Child>& children() const { return children_; }
  pid_t pid_of(const std::string& name) const;
  bool any_running() const;

 private:
  void close_notify(Child& c);
  std::vector<Child> children_;
  unsigned next_socket_ = 0;
};

// CPU time (user + system) a process has used, from /proc/<pid>/stat, in seconds; negative if unreadable.
double process_cpu_seconds(pid_t pid);

}  // namespace focrt::stack_tools
