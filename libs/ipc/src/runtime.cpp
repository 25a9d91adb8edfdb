#include "focrt/ipc/runtime.hpp"

#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "focrt/ipc/channel.hpp"
#include "iceoryx_hoofs/log/logmanager.hpp"
#include "iceoryx_posh/runtime/posh_runtime.hpp"

extern char** environ;

namespace focrt::ipc {
namespace {

using Clock = std::chrono::steady_clock;

bool wait_for(std::chrono::milliseconds timeout, bool want_running) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    if (roudi_running() == want_running) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

namespace {
bool socket_answers(const std::string& path) noexcept {
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  const bool alive = connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
  close(fd);
  return alive;
}
}  // namespace

bool roudi_running() noexcept {
  return socket_answers(kRoudiSocketPath);
}

std::string roudi_not_running_message() {
  return "RouDi (iceoryx daemon) is not running: start it with 'iox-roudi -c config/roudi.toml' or run the "
         "whole stack with 'focrt launch <deployment.yaml>'";
}

rt::Status init_runtime(const std::string& app_name, std::chrono::milliseconds wait_for_roudi) {
  if (app_name.empty() || app_name.size() > iox::MAX_RUNTIME_NAME_LENGTH) {
    return rt::Status::failure("iceoryx runtime name '" + app_name + "' must be 1.." +
                               std::to_string(iox::MAX_RUNTIME_NAME_LENGTH) + " characters");
  }
  if (app_name.find('/') != std::string::npos) {
    return rt::Status::failure("iceoryx runtime name '" + app_name + "' must not contain '/'");
  }
  if (!wait_for(wait_for_roudi, true)) {
    return rt::Status::failure(app_name + ": " + roudi_not_running_message() + " (waited " +
                               std::to_string(wait_for_roudi.count()) + " ms for " + kRoudiSocketPath + ")");
  }
  // iceoryx logs every registration at debug level; a focrt process shows only its warnings and errors
  // unless FOCRT_IOX_DEBUG is set.
  if (std::getenv("FOCRT_IOX_DEBUG") == nullptr) {
    iox::log::LogManager::GetLogManager().SetDefaultLogLevel(iox::log::LogLevel::kWarn);
  }
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wrestrict"
  iox::runtime::PoshRuntime::initRuntime(iox::RuntimeName_t(iox::cxx::TruncateToCapacity, app_name.c_str()));
#pragma GCC diagnostic pop
  return rt::Status::success();
}

std::vector<std::string> stale_roudi_file_candidates() {
  std::vector<std::string> files{"/dev/shm/iceoryx_mgmt", kRoudiSocketPath, "/tmp/roudi.lock",
                                 "/tmp/iox-unique-roudi.lock"};
  // The payload segment is named after RouDi's group (e.g. /dev/shm/root).
  if (const group* g = getgrgid(getegid()); g != nullptr && g->gr_name != nullptr) {
    files.push_back(std::string("/dev/shm/") + g->gr_name);
  }
  return files;
}

std::vector<std::string> clean_stale_roudi_files() {
  std::vector<std::string> removed;
  if (roudi_running()) return removed;
  for (const std::string& f : stale_roudi_file_candidates()) {
    if (unlink(f.c_str()) == 0) removed.push_back(f);
  }
  return removed;
}

rt::Result<RoudiProcess> RoudiProcess::start(const Options& options) {
  if (roudi_running()) {
    return rt::Result<RoudiProcess>::failure(
        "a RouDi is already running on this host (only one can run: it owns /iceoryx_mgmt and " +
        std::string(kRoudiSocketPath) + ")");
  }
  clean_stale_roudi_files();

  std::vector<std::string> args{options.executable, "-l", options.log_level, "-m",
                                options.process_monitoring ? "on" : "off"};
  if (!options.config_file.empty()) {
    if (access(options.config_file.c_str(), R_OK) != 0) {
      return rt::Result<RoudiProcess>::failure("RouDi config " + options.config_file +
                                               " is not readable: " + std::strerror(errno));
    }
    args.push_back("-c");
    args.push_back(options.config_file);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, options.log_file.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, options.executable.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    return rt::Result<RoudiProcess>::failure("cannot start " + options.executable + ": " + std::strerror(rc));
  }
  RoudiProcess roudi(pid);
  const auto deadline = Clock::now() + options.start_timeout;
  while (!roudi_running()) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      roudi.pid_ = -1;
      return rt::Result<RoudiProcess>::failure(options.executable + " exited during start-up (status " +
                                               std::to_string(status) + "); see " + options.log_file);
    }
    if (Clock::now() >= deadline) {
      (void)roudi.stop(std::chrono::milliseconds(1000));
      return rt::Result<RoudiProcess>::failure(options.executable + " did not come up within " +
                                               std::to_string(options.start_timeout.count()) + " ms");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return roudi;
}

RoudiProcess::RoudiProcess(RoudiProcess&& other) noexcept : pid_(other.pid_) {
  other.pid_ = -1;
}

RoudiProcess& RoudiProcess::operator=(RoudiProcess&& other) noexcept {
  if (this != &other) {
    (void)stop();
    pid_ = other.pid_;
    other.pid_ = -1;
  }
  return *this;
}

RoudiProcess::~RoudiProcess() {
  (void)stop();
}

rt::Status RoudiProcess::stop(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return rt::Status::success();
  kill(pid_, SIGTERM);
  const auto deadline = Clock::now() + timeout;
  bool exited = false;
  while (Clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::string problem;
  if (!exited) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    problem = "RouDi did not stop within " + std::to_string(timeout.count()) + " ms of SIGTERM; killed";
  }
  pid_ = -1;
  clean_stale_roudi_files();
  return problem.empty() ? rt::Status::success() : rt::Status::failure(problem);
}

// g++ 12 at -O3 reports impossible bounds inside iceoryx's fixed string and std::string concatenation here
// (-Warray-bounds / -Wrestrict false positives); the inputs are bounded by TruncateToCapacity.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wrestrict"
#pragma GCC diagnostic ignored "-Wstringop-overflow"
iox::capro::ServiceDescription service_description(std::string_view robot, std::string_view topic,
                                                   std::string_view topic_suffix) {
  std::string event(topic);
  if (!topic_suffix.empty()) {
    event.push_back('.');
    event.append(topic_suffix);
  }
  const std::string instance(robot);
  const std::string service(kServiceName);
  return iox::capro::ServiceDescription(
      iox::capro::IdString_t(iox::cxx::TruncateToCapacity, service.c_str()),
      iox::capro::IdString_t(iox::cxx::TruncateToCapacity, instance.c_str()),
      iox::capro::IdString_t(iox::cxx::TruncateToCapacity, event.c_str()));
}
#pragma GCC diagnostic pop

}  // namespace focrt::ipc
