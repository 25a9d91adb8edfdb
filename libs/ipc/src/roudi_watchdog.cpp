#include "focrt/ipc/runtime.hpp"

#include <sys/syscall.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace focrt::ipc {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The state letter of /proc/<pid>/stat (after the parenthesised command, which may contain spaces); 0 if
// the process is gone.
char process_state(pid_t pid) {
  const std::string stat = read_text("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  if (close == std::string::npos || close + 2 >= stat.size()) return 0;
  return stat[close + 2];
}

// Voluntary + involuntary context switches: unchanged means the thread has not run at all.
long long context_switches(const std::string& task_dir) {
  std::istringstream in(read_text(task_dir + "/status"));
  long long total = -1;
  for (std::string line; std::getline(in, line);) {
    for (const char* key : {"voluntary_ctxt_switches:", "nonvoluntary_ctxt_switches:"}) {
      if (line.rfind(key, 0) == 0)
        total = (total < 0 ? 0 : total) + std::stoll(line.substr(std::strlen(key)));
    }
  }
  return total;
}

// True if the thread is blocked inside futex(2) (first field of /proc/.../syscall is the syscall number;
// "running" or unreadable means it is not known to be blocked).
bool in_futex(const std::string& task_dir) {
  std::istringstream in(read_text(task_dir + "/syscall"));
  std::string first;
  in >> first;
  return !first.empty() && first != "running" && first.find_first_not_of("0123456789") == std::string::npos &&
         std::stol(first) == SYS_futex;
}

}  // namespace

RoudiWatchdog::RoudiWatchdog(pid_t roudi_pid, std::chrono::milliseconds stuck_after)
    : pid_(roudi_pid), stuck_after_ns_(static_cast<std::int64_t>(stuck_after.count()) * 1'000'000) {}

std::string RoudiWatchdog::poll(std::int64_t now_ns) {
  const char state = process_state(pid_);
  if (state == 0 || state == 'Z' || state == 'X') {
    return "RouDi (pid " + std::to_string(pid_) + ") has exited";
  }
  if (threads_.empty()) {
    std::error_code ec;
    const std::string tasks = "/proc/" + std::to_string(pid_) + "/task";
    for (const auto& e : std::filesystem::directory_iterator(tasks, ec)) {
      std::string name = read_text(e.path().string() + "/comm");
      while (!name.empty() && name.back() == '\n') name.pop_back();
      if (name == "Mon+Discover" || name == "IPC-msg-process") {
        threads_.push_back({static_cast<pid_t>(std::stol(e.path().filename().string())), name, -1, now_ns});
      }
    }
  }
  for (Watched& t : threads_) {
    const std::string dir = "/proc/" + std::to_string(pid_) + "/task/" + std::to_string(t.tid);
    const long long switches = context_switches(dir);
    if (switches < 0) continue;  // the thread is gone: RouDi is shutting down, the process check covers it
    if (switches != t.switches || !in_futex(dir)) {
      t.switches = switches;
      t.since_ns = now_ns;
      continue;
    }
    if (now_ns - t.since_ns >= stuck_after_ns_) {
      char ms[32];
      std::snprintf(ms, sizeof(ms), "%.0f", static_cast<double>(now_ns - t.since_ns) * 1e-6);
      return "RouDi (pid " + std::to_string(pid_) + ") is wedged: its " + t.name +
             " thread has been blocked on a " + "mutex for " + ms +
             " ms (a process killed while it held an iceoryx port's lock; iceoryx 2.0, " +
             "github.com/eclipse-iceoryx/iceoryx/issues/2193): no process can register, connect or be " +
             "cleaned up any more";
    }
  }
  return {};
}

}  // namespace focrt::ipc
