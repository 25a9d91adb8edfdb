// Helpers of the multi-process stack tests: a private RouDi, `focrt launch` as a child, deployments written
// into a temporary directory, the pids the launcher reports, and what must be gone after a stop (processes,
// /dev/shm segments, RouDi's socket). Every test is its own process (gtest_discover_tests), so each one may
// register with its own RouDi.
#pragma once

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/stack_tools/launcher.hpp"

namespace stack_test {

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline std::set<std::string> dir_entries(const std::string& dir) {
  std::set<std::string> out;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) out.insert(e->d_name);
    ::closedir(d);
  }
  return out;
}

// Waits (up to `timeout`) until no RouDi answers: another test or agent may be finishing with its own.
inline bool wait_no_roudi(std::chrono::seconds timeout = std::chrono::seconds(30)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (focrt::ipc::roudi_running()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return true;
}

// The private RouDi and iceoryx runtime of a test process, shared by every test in it (a process registers
// with iceoryx once). Stopped at exit after the runtime has deregistered: the atexit handler is installed
// before the runtime exists, so it runs after the runtime's destructor (a RouDi that shuts down sends
// SIGTERM to every process still registered with it). Needs FOCRT_CONFIG_DIR (config/roudi.toml).
inline std::optional<focrt::ipc::RoudiProcess>& private_roudi() {
  static std::optional<focrt::ipc::RoudiProcess> r;
  return r;
}
inline std::string& private_runtime_name() {
  static std::string name;
  return name;
}
inline void stop_private_roudi() {
  if (private_roudi()) (void)private_roudi()->stop();
  const std::string sock = "/tmp/" + private_runtime_name();  // the runtime's socket and lock file
  std::remove(sock.c_str());
  std::remove((sock + ".lock").c_str());
}
// Starts them on the first call (runtime "<runtime_prefix>-<pid>"); "" on success, else what failed.
inline std::string start_private_roudi(const std::string& runtime_prefix, const std::string& roudi_log = {}) {
  if (private_roudi()) return {};
  if (!wait_no_roudi()) return "another RouDi keeps running on this host";
  focrt::ipc::RoudiProcess::Options o;
  o.config_file = FOCRT_CONFIG_DIR "/roudi.toml";
  if (!roudi_log.empty()) o.log_file = roudi_log;
  auto r = focrt::ipc::RoudiProcess::start(o);
  if (!r.ok()) return r.error();
  private_roudi().emplace(std::move(*r));
  private_runtime_name() = runtime_prefix + "-" + std::to_string(::getpid());
  std::atexit(stop_private_roudi);
  auto s = focrt::ipc::init_runtime(private_runtime_name());
  return s.ok() ? std::string() : s.message();
}

// A temporary directory with a copy of a shipped deployment whose text is edited by `edit`.
struct TempDeployment {
  std::string dir;
  std::string path;
  TempDeployment(const std::string& shipped, const std::function<std::string(std::string)>& edit,
                 const std::string& file_name = "deployment.yaml") {
    char tmpl[] = "/tmp/focrt-stack-test-XXXXXX";
    dir = ::mkdtemp(tmpl);
    path = dir + "/" + file_name;
    std::ofstream(path) << edit(read_file(std::string(FOCRT_CONFIG_DIR) + "/" + shipped));
  }
  ~TempDeployment() {
    if (!dir.empty()) std::system(("rm -rf '" + dir + "'").c_str());
  }
};

// Replaces the first occurrence of `from` (which must exist) by `to`.
inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto p = text.find(from);
  if (p != std::string::npos) text.replace(p, from.size(), to);
  return text;
}

// This loaded 2-core VM runs the simulator up to a few ms behind real time now and then, which a 3-reply
// stale limit (3 ms) turns into a stale-motor fault: the tests pin 20, as the shipped deployments now ship.
inline std::string test_tuning(std::string yaml) {
  yaml = replace(yaml, "stale_cycles_limit: 3", "stale_cycles_limit: 20");
  yaml = replace(yaml, "telemetry:\n  enabled: true", "telemetry:\n  enabled: false");
  return yaml;
}

// `focrt launch FILE` as a child whose stderr goes to a file.
class Launch {
 public:
  Launch(const std::string& deployment, const std::string& log_dir, std::vector<std::string> extra = {}) {
    log_dir_ = log_dir;
    stderr_path_ = log_dir + "/launch.stderr";
    std::vector<std::string> args{"launch",         deployment,
                                  "--log-dir",      log_dir,
                                  "--bin-dir",      FOCRT_APPS_DIR "/focrt",
                                  "--roudi-config", FOCRT_CONFIG_DIR "/roudi.toml"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto s = group_.start(focrt::stack_tools::ChildSpec{"focrt", FOCRT_CLI, args, stderr_path_, {}});
    started_ = s.ok();
  }
  ~Launch() { stop(); }

  bool started() const { return started_; }
  pid_t pid() const { return group_.pid_of("focrt"); }
  std::string stderr_text() const { return read_file(stderr_path_); }
  std::string log(const std::string& process) const { return read_file(log_dir_ + "/" + process + ".log"); }

  // The pids the launcher reported ("focrt launch: started NAME (pid N)").
  std::map<std::string, pid_t> pids() const {
    std::map<std::string, pid_t> out;
    const std::regex re("started (\\S+) \\(pid (\\d+)\\)");
    const std::string text = stderr_text();
    for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
      out[(*it)[1]] = static_cast<pid_t>(std::stoi((*it)[2]));
    }
    return out;
  }
  // Waits until the launcher reports `n` started processes and the end of its start-up ("N processes
  // started"): a process that dies before that line is a start-up failure, and the launcher stops the rest.
  bool wait_started(std::size_t n, std::chrono::seconds timeout = std::chrono::seconds(20)) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (pids().size() < n || stderr_text().find(" processes started") == std::string::npos) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return true;
  }
  // SIGTERM; the launcher's exit status (waitpid form), or nullopt if already stopped.
  std::optional<int> stop() {
    if (!group_.any_running()) return std::nullopt;
    const auto exits = group_.stop_all(std::chrono::milliseconds(15000));
    return exits.empty() ? std::nullopt : std::optional<int>(exits[0].wait_status);
  }
  // Waits for the launcher to end by itself (--duration).
  std::optional<int> wait(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      for (const auto& e : group_.reap()) return e.wait_status;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return std::nullopt;
  }

 private:
  focrt::stack_tools::ProcessGroup group_;
  std::string log_dir_, stderr_path_;
  bool started_ = false;
};

inline bool process_gone(pid_t pid) {
  return ::kill(pid, 0) != 0 && errno == ESRCH;
}

inline std::string make_log_dir() {
  char tmpl[] = "/tmp/focrt-stack-logs-XXXXXX";
  return ::mkdtemp(tmpl);
}

// Polls `f` every `step` until it returns true or `timeout` passes.
inline bool poll_until(const std::function<bool()>& f, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds step = std::chrono::milliseconds(10)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!f()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(step);
  }
  return true;
}

}  // namespace stack_test
