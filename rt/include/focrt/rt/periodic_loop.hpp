// PeriodicLoop: the absolute-time periodic loop of a real-time process. Each cycle is released at a point of
// a fixed grid (start + k·period) by clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), so timing errors never
// accumulate. A cycle whose work ends at or after the next release is an overrun: it is counted, the
// releases it ran over are counted as missed periods, and the next release is the first grid point after
// the work ended — never a burst of catch-up cycles. Wake-up lateness and work time go into fixed
// histograms. Nothing here allocates after construction.
//
//   rt::PeriodicLoop loop(1'000'000);                 // 1 kHz
//   loop.run([&](const rt::CycleInfo& c) { ...; });  // until SIGTERM/SIGINT (rt::process_stop_flag())
#pragma once

#include <cerrno>
#include <cstdint>
#include <optional>
#include <type_traits>

#include "focrt/rt/clock.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/stop_signal.hpp"

namespace focrt::rt {

struct CycleInfo {
  std::uint64_t cycle = 0;      // 0, 1, 2, ... (cycles actually run, not grid points)
  std::int64_t release_ns = 0;  // the grid point this cycle was released at
  std::int64_t wake_ns = 0;     // when the loop actually woke
};

struct LoopCounters {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;        // cycles whose work ended at or after the next release
  std::uint64_t missed_periods = 0;  // grid points skipped (not run) because of overruns
};

class PeriodicLoop {
 public:
  explicit PeriodicLoop(std::int64_t period_ns) : period_ns_(period_ns > 0 ? period_ns : 1) {}

  std::int64_t period_ns() const noexcept { return period_ns_; }

  // Anchors the grid: the first release is start_ns + period (default: now + period).
  void start(std::optional<std::int64_t> start_ns = std::nullopt) noexcept {
    next_release_ns_ = (start_ns ? *start_ns : now_ns()) + period_ns_;
  }

  // RT: sleeps until the next release. Returns nullopt when `stop` was requested (checked before sleeping
  // and after every EINTR).
  std::optional<CycleInfo> wait(const StopFlag& stop = process_stop_flag()) noexcept {
    const timespec ts = to_timespec(next_release_ns_);
    while (true) {
      if (stop.requested()) return std::nullopt;
      const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      if (rc == 0) break;
      if (rc != EINTR) break;  // EINVAL cannot happen with a normalised timespec; do not spin
    }
    if (stop.requested()) return std::nullopt;
    CycleInfo info;
    info.cycle = counters_.cycles;
    info.release_ns = next_release_ns_;
    info.wake_ns = now_ns();
    current_ = info;
    wake_latency_.record(info.wake_ns - info.release_ns);
    return info;
  }

  // RT: ends the cycle begun by wait(): records the work time, counts an overrun and re-anchors if needed.
  void finish() noexcept { finish_at(now_ns()); }

  // As finish(), with the end time given (tests, or a caller that already read the clock).
  void finish_at(std::int64_t end_ns) noexcept {
    ++counters_.cycles;
    cycle_time_.record(end_ns - current_.wake_ns);
    const std::int64_t next = current_.release_ns + period_ns_;
    if (end_ns < next) {
      next_release_ns_ = next;
      return;
    }
    ++counters_.overruns;
    // First grid point strictly after end_ns.
    const std::int64_t periods_late = (end_ns - current_.release_ns) / period_ns_;  // >= 1
    counters_.missed_periods += static_cast<std::uint64_t>(periods_late);
    next_release_ns_ = current_.release_ns + (periods_late + 1) * period_ns_;
    // The cycles skipped here are counted, not run: the next cycle is released once, in the future.
  }

  // Runs body(const CycleInfo&) once per period until `stop` is requested or the body returns false.
  template <class Body>
  void run(Body&& body, const StopFlag& stop = process_stop_flag()) {
    start();
    while (true) {
      const std::optional<CycleInfo> info = wait(stop);
      if (!info) return;
      bool keep_going = true;
      if constexpr (std::is_same_v<std::invoke_result_t<Body&, const CycleInfo&>, bool>) {
        keep_going = body(*info);
      } else {
        body(*info);
      }
      finish();
      if (!keep_going) return;
    }
  }

  const LoopCounters& counters() const noexcept { return counters_; }
  const LatencyHistogram& wake_latency() const noexcept { return wake_latency_; }
  const LatencyHistogram& cycle_time() const noexcept { return cycle_time_; }
  std::int64_t next_release_ns() const noexcept { return next_release_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_release_ns_ = 0;
  CycleInfo current_{};
  LoopCounters counters_{};
  LatencyHistogram wake_latency_;
  LatencyHistogram cycle_time_;
};

}  // namespace focrt::rt
