// StopFlag and the SIGTERM/SIGINT handlers that set it: how every focrt process is told to end its loop.
// The handler only stores into a lock-free atomic (async-signal-safe); the loop notices the flag at its next
// wake-up (clock_nanosleep returns EINTR on the signal, data loops wait in bounded slices), runs its
// shutdown path (commands motors to stop) and returns. Nothing here may allocate, lock or log.
#pragma once

#include <atomic>

#include "focrt/rt/status.hpp"

namespace focrt::rt {

class StopFlag {
 public:
  // RT: async-signal-safe.
  bool requested() const noexcept { return requested_.load(std::memory_order_acquire); }
  void request() noexcept { requested_.store(true, std::memory_order_release); }
  void reset() noexcept { requested_.store(false, std::memory_order_release); }

 private:
  static_assert(std::atomic<bool>::is_always_lock_free);
  std::atomic<bool> requested_{false};
};

// The flag the signal handlers set; loops use it by default.
StopFlag& process_stop_flag() noexcept;

// Installs SIGTERM and SIGINT handlers (sigaction without SA_RESTART, so blocking calls return EINTR)
// that set process_stop_flag(). Idempotent.
Status install_stop_signal_handlers();

// The signal number that requested the stop, 0 if none (or if the stop was requested programmatically).
int last_stop_signal() noexcept;

}  // namespace focrt::rt
