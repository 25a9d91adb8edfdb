#include "focrt/stack_tools/launcher.hpp"

#include "focrt/rt/loop_watchdog.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace focrt::stack_tools {
namespace {

bool executable_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

// An abstract-namespace unix datagram socket bound to `name` (without the leading '@'); -1 on failure.
int bind_notify_socket(const std::string& name, std::string* error) {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    *error = std::string("socket: ") + std::strerror(errno);
    return -1;
  }
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  addr.sun_path[0] = '\0';
  std::memcpy(addr.sun_path + 1, name.data(), name.size());
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), len) != 0) {
    *error = "bind @" + name + ": " + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

std::vector<std::string> stack_process_names(const config::Deployment& d) {
  std::vector<std::string> names;
  if (d.uses_sim_bus()) names.emplace_back("focrt-motor-sim");
  names.emplace_back("focrt-can-transport");
  names.emplace_back("focrt-supervisor");
  names.emplace_back("focrt-impedance");
  if (d.telemetry.enabled) names.emplace_back("focrt-telemetry");
  return names;
}

std::string self_directory() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

std::string find_executable(const std::string& name, const std::vector<std::string>& search_dirs) {
  for (const std::string& dir : search_dirs) {
    if (executable_file(dir + "/" + name)) return dir + "/" + name;
    if (executable_file(dir + "/../" + name + "/" + name)) return dir + "/../" + name + "/" + name;
  }
  if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    std::string dir;
    while (std::getline(ss, dir, ':')) {
      if (!dir.empty() && executable_file(dir + "/" + name)) return dir + "/" + name;
    }
  }
  return {};
}

rt::Result<std::vector<ChildSpec>> plan_stack(const config::Deployment& d, const StackPlanOptions& o) {
  using R = rt::Result<std::vector<ChildSpec>>;
  std::vector<ChildSpec> plan;
  std::string missing;
  for (const std::string& name : stack_process_names(d)) {
    ChildSpec c;
    c.name = name;
    c.executable = find_executable(name, o.search_dirs);
    if (c.executable.empty()) {
      missing += (missing.empty() ? "" : ", ") + name;
      continue;
    }
    // focrt-telemetry takes the deployment as its positional argument; the RT processes as --deployment.
    c.args = name == "focrt-telemetry" ? std::vector<std::string>{o.deployment_path}
                                       : std::vector<std::string>{"--deployment", o.deployment_path};
    if (name == "focrt-motor-sim")
      c.args.insert(c.args.end(), o.extra_args_motor_sim.begin(), o.extra_args_motor_sim.end());
    if (!o.log_dir.empty()) c.log_path = o.log_dir + "/" + name + ".log";
    c.notify_ready = true;  // every focrt process sends READY=1 once active (rt::SystemdNotifier)
    plan.push_back(std::move(c));
  }
  if (!missing.empty()) {
    std::string dirs;
    for (const auto& s : o.search_dirs) dirs += " " + s;
    return R::failure("cannot find the executable(s) " + missing + " (looked in" + dirs +
                      ", their ../<name>/ folders and $PATH; build them or pass --bin-dir)");
  }
  return plan;
}

std::string ProcessGroup::Exit::describe() const {
  char buf[256];
  if (WIFSIGNALED(wait_status)) {
    std::snprintf(buf, sizeof(buf), "%s (pid %d) was killed by signal %d (%s)", name.c_str(),
                  static_cast<int>(pid), WTERMSIG(wait_status), strsignal(WTERMSIG(wait_status)));
  } else {
    const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
    std::snprintf(buf, sizeof(buf), "%s (pid %d) exited with status %d%s", name.c_str(),
                  static_cast<int>(pid), code,
                  code == rt::kExitLoopStuck ? " (its RT loop was stuck: see its log)" : "");
  }
  return buf;
}

ProcessGroup::~ProcessGroup() {
  if (any_running()) stop_all();
  for (Child& c : children_) close_notify(c);
}

rt::Status ProcessGroup::start(const ChildSpec& spec) {
  // Everything the child needs is prepared before fork: after fork only async-signal-safe calls.
  std::vector<std::string> argv_s{spec.executable};
  argv_s.insert(argv_s.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  int log_fd = -1;
  if (!spec.log_path.empty()) {
    log_fd = ::open(spec.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) return rt::Status::failure("cannot open " + spec.log_path + ": " + std::strerror(errno));
  }
  // The readiness socket (sd_notify's NOTIFY_SOCKET, abstract: '@' + name), bound before the child exists.
  std::vector<std::pair<std::string, std::string>> env = spec.env;
  int notify_fd = -1;
  if (spec.notify_ready) {
    const std::string name =
        "focrt-launch-" + std::to_string(::getpid()) + "-" + std::to_string(next_socket_++) + "-" + spec.name;
    std::string error;
    notify_fd = bind_notify_socket(name, &error);
    if (notify_fd < 0) {
      if (log_fd >= 0) ::close(log_fd);
      return rt::Status::failure("cannot create the readiness socket of " + spec.name + ": " + error);
    }
    env.emplace_back("NOTIFY_SOCKET", "@" + name);
  }
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::string key = entry.substr(0, entry.find('='));
    bool replaced = false;
    for (const auto& kv : env) replaced = replaced || kv.first == key;
    if (!replaced) env_s.push_back(entry);
  }
  for (const auto& [k, v] : env) env_s.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) {
    if (log_fd >= 0) ::close(log_fd);
    if (notify_fd >= 0) ::close(notify_fd);
    return rt::Status::failure(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (log_fd >= 0) {
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
    }
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  if (log_fd >= 0) ::close(log_fd);
  children_.push_back(Child{spec, pid, true, 0, false, notify_fd});
  return rt::Status::success();
}

void ProcessGroup::close_notify(Child& c) {
  if (c.notify_fd >= 0) ::close(c.notify_fd);
  c.notify_fd = -1;
}

std::vector<std::string> ProcessGroup::poll_ready() {
  std::vector<std::string> ready;
  for (Child& c : children_) {
    if (c.notify_fd < 0) continue;
    // Each datagram is one sd_notify() message: newline-separated VAR=VALUE assignments.
    char buf[4096];
    ssize_t n = 0;
    while ((n = ::recv(c.notify_fd, buf, sizeof(buf), MSG_DONTWAIT)) > 0) {
      std::stringstream ss(std::string(buf, static_cast<std::size_t>(n)));
      std::string line;
      while (std::getline(ss, line)) {
        if (line == "READY=1" && !c.ready) {
          c.ready = true;
          ready.push_back(c.spec.name);
        }
      }
    }
  }
  return ready;
}

std::vector<ProcessGroup::Exit> ProcessGroup::reap() {
  std::vector<Exit> exits;
  for (Child& c : children_) {
    if (!c.running) continue;
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      c.wait_status = status;
      exits.push_back(Exit{c.spec.name, c.pid, status});
    }
  }
  return exits;
}

std::vector<ProcessGroup::Exit> ProcessGroup::stop_all(std::chrono::milliseconds timeout) {
  std::vector<Exit> exits;
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    Child& c = *it;
    if (!c.running) continue;
    ::kill(c.pid, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    bool ended = false;
    while (std::chrono::steady_clock::now() < deadline) {
      const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
      if (r == c.pid || (r < 0 && errno == ECHILD)) {
        ended = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!ended) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
    }
    c.running = false;
    c.wait_status = status;
    exits.push_back(Exit{c.spec.name, c.pid, status});
  }
  return exits;
}

pid_t ProcessGroup::pid_of(const std::string& name) const {
  for (const Child& c : children_) {
    if (c.spec.name == name) return c.pid;
  }
  return -1;
}

bool ProcessGroup::any_running() const {
  for (const Child& c : children_) {
    if (c.running) return true;
  }
  return false;
}

double process_cpu_seconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(f, line)) return -1.0;
  // Fields after the ")" of the command name: state is field 3; utime and stime are fields 14 and 15.
  const auto close = line.rfind(')');
  if (close == std::string::npos) return -1.0;
  std::stringstream ss(line.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && ss >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  const long hz = ::sysconf(_SC_CLK_TCK);
  return hz > 0 ? static_cast<double>(utime + stime) / static_cast<double>(hz) : -1.0;
}

}  // namespace focrt::stack_tools
