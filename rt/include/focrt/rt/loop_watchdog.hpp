// LoopWatchdog: ends an RT process whose loop spins without completing cycles. A thread one SCHED_FIFO
// priority above the loop (same CPU, inherited) wakes every check period (clock_nanosleep, never a busy
// poll) and looks at a counter the loop bumps each cycle (beat(), one relaxed atomic add: RT-safe) and at
// the loop thread's CPU-time clock. When the loop thread has burnt `stuck_after_ns` of CPU time without a
// beat, it is stuck (a stopped or starved loop burns none and is left alone) — in focrt the known cause is
// the iceoryx 2.0 publisher livelock that a subscriber process killed inside take() leaves behind (the
// publisher then spins for ever at its FIFO priority and starves its CPU; docs/host-stack.md) — and the
// watchdog writes one line to stderr and _exit()s with kExitLoopStuck. The process's death is what the rest
// of the stack already handles: the firmware watchdogs stop the motors, the supervisor or `focrt launch`
// reports it, systemd restarts the unit. It never tries to repair the loop, and it allocates nothing after
// start().
#pragma once

#include <time.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "focrt/rt/status.hpp"

namespace focrt::rt {

inline constexpr int kExitLoopStuck = 70;  // EX_SOFTWARE

struct LoopWatchdogOptions {
  std::string process;  // names the process in the message
  std::int64_t stuck_after_ns =
      250'000'000;  // CPU time of the loop thread without a beat (no cycle is near it)
  std::int64_t check_period_ns = 10'000'000;
  // Test hook: called (with the CPU time spun) instead of writing the message and _exit()ing (then the
  // watchdog stops checking).
  std::function<void(std::int64_t stuck_for_ns)> on_stuck;
};

class LoopWatchdog {
 public:
  // Starts the watchdog thread. Call it from the loop's own thread (its CPU-time clock is the one
  // watched), after setup_realtime (the watchdog inherits CPU and policy).
  static Result<std::unique_ptr<LoopWatchdog>> start(LoopWatchdogOptions options);
  // With the default times.
  static Result<std::unique_ptr<LoopWatchdog>> start(std::string process) {
    LoopWatchdogOptions o;
    o.process = std::move(process);
    return start(std::move(o));
  }
  ~LoopWatchdog();
  LoopWatchdog(const LoopWatchdog&) = delete;
  LoopWatchdog& operator=(const LoopWatchdog&) = delete;

  // RT: the loop completed (or is alive in) a cycle.
  void beat() noexcept { beats_.fetch_add(1, std::memory_order_relaxed); }
  // Stops and joins the thread (before the process's own deactivation, which may legitimately be slow).
  void stop() noexcept;

 private:
  explicit LoopWatchdog(LoopWatchdogOptions options);
  void watch() noexcept;

  LoopWatchdogOptions options_;
  std::string message_;  // prepared at start: the stuck path must not allocate
  clockid_t loop_cpu_clock_{};
  std::atomic<std::uint64_t> beats_{0};
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace focrt::rt
