// The iceoryx runtime of a focrt process, and RouDi, the daemon it needs. init_runtime() checks that RouDi is
// alive first and fails within `wait_for_roudi` with a message that says how to start it, instead of
// iceoryx's own 60 s wait followed by an abort. RoudiProcess starts and stops a RouDi (focrt launch, tests)
// and cleans what a killed RouDi leaves behind. Not RT: configure / deactivate only.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "focrt/rt/status.hpp"

namespace focrt::ipc {

// RouDi's unix-domain datagram socket. A live RouDi accepts a connect(); the file left behind by a killed
// RouDi refuses it (ECONNREFUSED), so the file's existence is not a signal (nor is /dev/shm/iceoryx_mgmt).
inline constexpr const char* kRoudiSocketPath = "/tmp/roudi";

bool roudi_running() noexcept;

// "RouDi (iceoryx daemon) is not running: start it with 'iox-roudi -c config/roudi.toml' or ..."
std::string roudi_not_running_message();

// Registers this process with RouDi as `app_name` (unique per host; at most 100 characters). Waits up to
// `wait_for_roudi` for RouDi to appear (a launcher may have just started it). Call once per process.
rt::Status init_runtime(const std::string& app_name,
                        std::chrono::milliseconds wait_for_roudi = std::chrono::milliseconds(2000));

// Files a RouDi killed with SIGKILL leaves behind (shared memory, socket, locks). Removed by
// clean_stale_roudi_files() only when no RouDi answers; returns what it removed.
std::vector<std::string> stale_roudi_file_candidates();
std::vector<std::string> clean_stale_roudi_files();

// A RouDi child process.
class RoudiProcess {
 public:
  struct Options {
    std::string executable = "iox-roudi";
    std::string config_file;             // -c; empty = RouDi's built-in mempools
    std::string log_file = "/dev/null";  // RouDi's stdout and stderr
    std::string log_level = "warning";
    std::chrono::milliseconds start_timeout{5000};
    // RouDi's process monitoring (`-m on`): removes a process that has been silent for 1.5 s. Off by
    // default because in iceoryx 2.0.3 that removal locks each of the dead process's publisher ports, and
    // a process SIGKILLed while publishing leaves its port's (non-robust, shared-memory) mutex locked for
    // ever: RouDi's discovery thread then blocks for good and no process can register or connect again
    // (docs/host-stack.md, "Process death"). Off, a dead process's ports stay registered and silent.
    bool process_monitoring = false;
  };

  // Fails if a RouDi already runs on this host (there can be only one) or if it does not come up in time.
  static rt::Result<RoudiProcess> start(const Options& options);

  RoudiProcess(RoudiProcess&& other) noexcept;
  RoudiProcess& operator=(RoudiProcess&& other) noexcept;
  RoudiProcess(const RoudiProcess&) = delete;
  RoudiProcess& operator=(const RoudiProcess&) = delete;
  ~RoudiProcess();

  pid_t pid() const { return pid_; }
  // SIGTERM, wait up to `timeout`, then SIGKILL; then removes any files it left. Idempotent.
  rt::Status stop(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));

 private:
  explicit RoudiProcess(pid_t pid) : pid_(pid) {}
  pid_t pid_ = -1;
};

// Watches a RouDi process from outside, through /proc, for the two ways it stops serving the stack: it
// exited (iceoryx reacts to a fatal error with abort()), or one of its two service threads ("Mon+Discover":
// discovery and monitoring; "IPC-msg-process": registration and port requests) has been blocked on a futex
// without waking for `stuck_after` (a mutex that a dead process still owns; both threads otherwise wake
// several times a second). It only reads /proc/<pid>, so it can neither disturb nor unblock RouDi. Not RT.
class RoudiWatchdog {
 public:
  explicit RoudiWatchdog(pid_t roudi_pid,
                         std::chrono::milliseconds stuck_after = std::chrono::milliseconds(2000));

  // Samples RouDi's threads (call every few tens of ms). Returns what is wrong, once it is: "" while RouDi
  // serves.
  std::string poll(std::int64_t now_ns);

 private:
  struct Watched {
    pid_t tid = -1;
    std::string name;
    long long switches = -1;
    std::int64_t since_ns = 0;  // since when the thread has been blocked in futex without a switch
  };
  pid_t pid_;
  std::int64_t stuck_after_ns_;
  std::vector<Watched> threads_;
};

}  // namespace focrt::ipc
