#include "focrt/rt/loop_watchdog.hpp"

#include <pthread.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>
#include <utility>

#include "focrt/rt/clock.hpp"
#include "focrt/rt/process_setup.hpp"

namespace focrt::rt {

LoopWatchdog::LoopWatchdog(LoopWatchdogOptions options) : options_(std::move(options)) {
  message_ = options_.process + ": RT loop stuck (spinning for " +
             std::to_string(options_.stuck_after_ns / 1'000'000) +
             " ms of CPU time without completing a cycle): ending the process (exit " +
             std::to_string(kExitLoopStuck) +
             ") so that its CPU is freed and the motors stop through their watchdogs. Known cause: the "
             "iceoryx 2.0 publisher livelock after a subscriber process was killed inside take() "
             "(docs/host-runtime.md); restart the stack.\n";
}

Result<std::unique_ptr<LoopWatchdog>> LoopWatchdog::start(LoopWatchdogOptions options) {
  if (options.stuck_after_ns <= 0 || options.check_period_ns <= 0 ||
      options.check_period_ns > options.stuck_after_ns) {
    return Result<std::unique_ptr<LoopWatchdog>>::failure(
        "loop watchdog: need 0 < check period <= stuck-after time");
  }
  std::unique_ptr<LoopWatchdog> w(new LoopWatchdog(std::move(options)));
  if (pthread_getcpuclockid(pthread_self(), &w->loop_cpu_clock_) != 0) {
    return Result<std::unique_ptr<LoopWatchdog>>::failure(
        "loop watchdog: no CPU-time clock for the loop thread");
  }
  LoopWatchdog* raw = w.get();
  w->thread_ = std::thread([raw] { raw->watch(); });
  return w;
}

LoopWatchdog::~LoopWatchdog() {
  stop();
}

void LoopWatchdog::stop() noexcept {
  stopping_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void LoopWatchdog::watch() noexcept {
  // One FIFO priority above the loop it watches (inherited at creation): a loop spinning at its own
  // priority must not be able to starve its watchdog. Without RT scheduling this is a no-op.
  (void)raise_thread_one_fifo_priority();
  // Stuck means spinning: the loop thread burns CPU time without beating. A loop that is merely not
  // running (SIGSTOP, a debugger, starved by a higher priority) accumulates no CPU time and is left alone.
  auto loop_cpu_ns = [this]() -> std::int64_t {
    timespec ts{};
    if (clock_gettime(loop_cpu_clock_, &ts) != 0) return -1;  // the thread is gone
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  };
  std::uint64_t last_beats = beats_.load(std::memory_order_relaxed);
  std::int64_t cpu_at_last_beat = loop_cpu_ns();
  std::int64_t next_ns = now_ns();
  while (!stopping_.load(std::memory_order_acquire)) {
    next_ns += options_.check_period_ns;
    const timespec ts = to_timespec(next_ns);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const std::int64_t now = now_ns();
    if (next_ns < now - options_.check_period_ns) next_ns = now;  // we were starved: do not catch up
    const std::uint64_t beats = beats_.load(std::memory_order_relaxed);
    const std::int64_t cpu = loop_cpu_ns();
    if (beats != last_beats || cpu < 0) {
      last_beats = beats;
      cpu_at_last_beat = cpu;
      continue;
    }
    const std::int64_t spun = cpu - cpu_at_last_beat;
    if (spun < options_.stuck_after_ns || stopping_.load(std::memory_order_acquire)) continue;
    if (options_.on_stuck) {
      options_.on_stuck(spun);
      return;
    }
    (void)!::write(STDERR_FILENO, message_.data(), message_.size());
    ::_exit(kExitLoopStuck);
  }
}

}  // namespace focrt::rt
