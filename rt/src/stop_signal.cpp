#include "focrt/rt/stop_signal.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>

namespace focrt::rt {
namespace {

// Namespace-scope (constant-initialised) objects: a function-local static would need a guard that is not
// async-signal-safe if the first access came from the handler.
constinit StopFlag g_stop_flag;
constinit std::atomic<int> g_last_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void focrt_stop_signal_handler(int signo) {
  g_last_signal.store(signo, std::memory_order_relaxed);
  g_stop_flag.request();
}

}  // namespace

StopFlag& process_stop_flag() noexcept {
  return g_stop_flag;
}

int last_stop_signal() noexcept {
  return g_last_signal.load(std::memory_order_relaxed);
}

Status install_stop_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = focrt_stop_signal_handler;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: clock_nanosleep / waits return EINTR so the loop sees the flag
  for (int signo : {SIGTERM, SIGINT}) {
    if (sigaction(signo, &action, nullptr) != 0) {
      return Status::failure(std::string("sigaction(") + strsignal(signo) +
                             ") failed: " + std::strerror(errno));
    }
  }
  return Status::success();
}

}  // namespace focrt::rt
