// The scaffolding every focrt RT process (focrt-impedance, focrt-supervisor, focrt-can-transport,
// focrt-motor-sim) runs around its own loop body, written once:
//   configure   load_deployment, process_rate_hz, install_stop_handlers, init_ipc_runtime (errors printed,
//               with "<process>: " before the process's own)
//   activate    activate_realtime: the process table's rt entry applied, its warnings printed
//   loop        LoopGuard: the LoopWatchdog (a loop that stops completing cycles ends the process, see
//               docs/host-stack.md) and, in a binary built with FOCRT_APP_ALLOC_GUARD=1, the count of the
//               loop thread's heap allocations from activation on;
//               LoopStatsTicker: LoopStats published once per interval from the loop's figures;
//               DataLoopShell: both around a data-triggered loop's body (focrt-impedance, -supervisor)
//   deactivate  LoopGuard::finish (watchdog stopped, allocations counted), LoopStatsTicker::print_exit_line
// Header-only on purpose: FOCRT_APP_ALLOC_GUARD is a per-binary compile definition (focrt_add_rt_app), so
// LoopGuard is compiled into each app's own main. Only the loop-time members are RT-safe (marked RT).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/data_loop.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/loop_watchdog.hpp"
#include "focrt/rt/process_setup.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/rt/systemd_notify.hpp"
#include "focrt/stack_tools/loop_report.hpp"
#if FOCRT_APP_ALLOC_GUARD
#include "focrt/rt/alloc_guard.hpp"
#endif

namespace focrt::stack_tools {

// Configure: SIGTERM/SIGINT request the process's stop flag. false (printed) on failure.
inline bool install_stop_handlers(const char* process) {
  if (auto s = rt::install_stop_signal_handlers(); !s) {
    std::fprintf(stderr, "%s: %s\n", process, s.message().c_str());
    return false;
  }
  return true;
}

// Configure: this process's iceoryx runtime, named "<process>-<robot>". false (printed) on failure.
inline bool init_ipc_runtime(const char* process, const std::string& robot) {
  if (auto s = ipc::init_runtime(std::string(process) + "-" + robot); !s) {
    std::fprintf(stderr, "%s: %s\n", process, s.message().c_str());
    return false;
  }
  return true;
}

// Configure: the deployment file at `path`, validated; nullopt after printing what is wrong (file, line,
// key).
inline std::optional<config::Deployment> load_deployment(const std::string& path) {
  auto d = config::load_deployment(path);
  if (!d) {
    std::fprintf(stderr, "%s\n", d.error().c_str());
    return std::nullopt;
  }
  return std::move(*d);
}

// Configure: the cycle rate of a data-triggered process (the rate of the producer it wakes on): its
// process-table rate_hz, 1000 Hz without an entry.
inline double process_rate_hz(const config::Deployment& d, const char* process) {
  const auto spec = config::effective_process_rt(d, process);
  return spec ? spec->rate_hz : 1000.0;
}

// Activate: the deployment's process-table entry for `process` applied (SCHED_FIFO, CPU, memory lock);
// warnings (the development fallback) are printed and the report returned. nullopt (printed) when the
// process has no entry or its settings cannot be applied.
inline std::optional<rt::RtSetupReport> activate_realtime(const config::Deployment& d, const char* process) {
  const auto cfg = config::rt_config_for(d, process);
  if (!cfg) {
    std::fprintf(stderr, "%s: no process-table entry\n", process);
    return std::nullopt;
  }
  rt::RtSetupReport report = rt::setup_realtime(*cfg);
  if (!report.message.empty()) std::fprintf(stderr, "%s\n", report.message.c_str());
  if (!report.ok) return std::nullopt;
  return report;
}

// The loop's guards, constructed on the loop's thread right before its first cycle (after activation).
class LoopGuard {
 public:
  explicit LoopGuard(const char* process) : process_(process), watchdog_(rt::LoopWatchdog::start(process)) {}
  LoopGuard(const LoopGuard&) = delete;
  LoopGuard& operator=(const LoopGuard&) = delete;

  // false (printed) when the watchdog could not start: do not run the loop.
  bool ok() const {
    if (watchdog_) return true;
    std::fprintf(stderr, "%s: %s\n", process_, watchdog_.error().c_str());
    return false;
  }
  // RT: the loop is alive in a cycle.
  void beat() noexcept { (*watchdog_)->beat(); }
  // After the loop, before the (possibly slow) deactivation: stops and joins the watchdog.
  void stop_watchdog() noexcept { (*watchdog_)->stop(); }
  // The loop thread's heap allocations since construction; -1 in a binary built without the guard.
  long long allocations() const noexcept {
#if FOCRT_APP_ALLOC_GUARD
    return static_cast<long long>(allocations_.allocations());
#else
    return -1;
#endif
  }
  // After the loop: stop_watchdog(), then allocations().
  long long finish() noexcept {
    stop_watchdog();
    return allocations();
  }

 private:
  const char* process_;
  rt::Result<std::unique_ptr<rt::LoopWatchdog>>
      watchdog_;  // first: its thread's allocations precede the count
#if FOCRT_APP_ALLOC_GUARD
  rt::AllocationGuard allocations_;
#endif
};

// LoopStats once per interval (RT): figures() holds the loop's counters, due() says when a sample is due,
// publish() fills and sends it. The first sample is due at first_ns; later ones every interval_ns after it
// (after a stall, the next one interval_ns after the late one, never a burst).
class LoopStatsTicker {
 public:
  LoopStatsTicker(const char* process, std::int64_t period_ns, bool realtime, std::int64_t interval_ns,
                  std::int64_t first_ns) noexcept
      : process_(process), interval_ns_(interval_ns), next_ns_(first_ns) {
    figures_.period_ns = period_ns;
    figures_.realtime = realtime;
  }

  LoopFigures& figures() noexcept { return figures_; }
  const LoopFigures& figures() const noexcept { return figures_; }

  // RT: a data-triggered loop's counters and the dropped input samples, into figures().
  void set_counters(const rt::DataLoopCounters& c, std::uint64_t dropped_samples) noexcept {
    figures_.cycles = c.cycles;
    figures_.overruns = c.overruns;
    figures_.deadline_misses = c.deadline_misses;
    figures_.dropped_samples = dropped_samples;
  }

  // RT: true when a sample is due at `now` (and then schedules the next one).
  bool due(std::int64_t now) noexcept {
    if (now < next_ns_) return false;
    next_ns_ += interval_ns_;
    if (next_ns_ <= now) next_ns_ = now + interval_ns_;
    return true;
  }

  // RT: one LoopStats from figures() and the two histograms, with the next sequence number.
  template <class Publisher>
  void publish(Publisher& pub, const rt::LatencyHistogram& wake, const rt::LatencyHistogram& cycle) noexcept {
    pub.publish_with([&](interfaces::LoopStats& s) {
      fill_loop_stats(s, process_, figures_, wake, cycle);
      s.seq = ++seq_;
    });
  }

  // RT, for a data-triggered loop: when a sample is due at `now`, the loop's counters and `dropped_samples`
  // into figures() and one LoopStats published (wake latency from `wake`, cycle time from the loop). True
  // when it published.
  template <class Publisher>
  bool tick(std::int64_t now, const rt::DataTriggeredLoop& loop, std::uint64_t dropped_samples,
            Publisher& pub, const rt::LatencyHistogram& wake) noexcept {
    if (!due(now)) return false;
    set_counters(loop.counters(), dropped_samples);
    publish(pub, wake, loop.cycle_time());
    return true;
  }

  // Not RT: the machine-readable exit line (loop_report.hpp) from figures().
  void print_exit_line(long long loop_allocations) const {
    stack_tools::print_exit_line(stderr, process_, figures_, loop_allocations);
  }

 private:
  const char* process_;
  std::int64_t interval_ns_;
  std::int64_t next_ns_;
  std::uint64_t seq_ = 0;
  LoopFigures figures_;
};

// A data-triggered RT process's loop with what every such loop does around its body: the watchdog beat
// first, then, when due, LoopStats (the loop's counters, the dropped input samples, the wake latency) and
// the systemd watchdog kick. LoopStats at 10 Hz. Construct it on the loop's thread right before run().
class DataLoopShell {
 public:
  static constexpr std::int64_t kStatsIntervalNs = 100'000'000;

  DataLoopShell(const char* process, std::int64_t period_ns, bool realtime, rt::SystemdNotifier& notifier)
      : stats_(process, period_ns, realtime, kStatsIntervalNs, rt::now_ns()),
        guard_(process),
        notifier_(notifier) {}

  // false (printed) when the watchdog could not start: do not run the loop.
  bool ok() const { return guard_.ok(); }

  // Runs `loop` on `waiter` until the stop flag (or a callback returning false). dropped() gives the input's
  // dropped samples (e.g. a subscriber's sequence gaps); on_data / on_timeout are the process's own bodies.
  template <rt::Waiter W, class StatsPublisher, class Dropped, class OnData, class OnTimeout>
  void run(rt::DataTriggeredLoop& loop, W& waiter, StatsPublisher& stats_pub,
           const rt::LatencyHistogram& wake, Dropped&& dropped, OnData&& on_data, OnTimeout&& on_timeout) {
    auto around = [&](auto& body) {
      return [&](const rt::DataCycleInfo& info) -> bool {
        guard_.beat();
        bool keep_going = true;
        if constexpr (std::is_void_v<decltype(body(info))>) {
          body(info);
        } else {
          keep_going = body(info);
        }
        if (stats_.tick(info.wake_ns, loop, dropped(), stats_pub, wake)) notifier_.kick_if_due(info.wake_ns);
        return keep_going;
      };
    };
    loop.run(waiter, around(on_data), around(on_timeout));
  }

  LoopGuard& guard() noexcept { return guard_; }
  LoopStatsTicker& stats() noexcept { return stats_; }

 private:
  LoopStatsTicker stats_;
  LoopGuard guard_;  // after stats_: the allocation count starts last
  rt::SystemdNotifier& notifier_;
};

}  // namespace focrt::stack_tools
