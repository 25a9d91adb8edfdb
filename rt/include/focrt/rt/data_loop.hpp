// DataTriggeredLoop: the loop of a process that wakes on data (focrt-impedance on MotorStates, the
// supervisor on JointCommands) instead of a timer. It waits on a Waiter — anything with
// `bool wait_for_ns(std::int64_t timeout_ns)` that returns true when data is ready (ipc::Waiter wraps an
// iceoryx WaitSet) — with a deadline: when no data arrives within `deadline_ns` of the previous wake-up, a
// deadline miss is counted and on_timeout() runs (the supervisor's heartbeat-loss reaction lives there),
// then the deadline is re-anchored at that moment. A data cycle whose work exceeds `budget_ns` is an
// overrun. Waits are sliced (at most kStopCheckSliceNs) so SIGTERM ends the loop promptly. No allocation.
#pragma once

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <type_traits>

#include "focrt/rt/clock.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/stop_signal.hpp"

namespace focrt::rt {

template <class W>
concept Waiter = requires(W& w, std::int64_t timeout_ns) {
  { w.wait_for_ns(timeout_ns) } -> std::same_as<bool>;
};

struct DataCycleInfo {
  std::uint64_t cycle = 0;              // data cycles so far
  std::int64_t wake_ns = 0;             // when the loop woke
  bool timed_out = false;               // true in on_timeout()
  std::int64_t since_last_data_ns = 0;  // time since the previous data wake-up (0 for the first)
};

struct DataLoopCounters {
  std::uint64_t cycles = 0;           // data cycles
  std::uint64_t overruns = 0;         // data cycles whose work took longer than the budget
  std::uint64_t deadline_misses = 0;  // deadlines that passed with no data
};

class DataTriggeredLoop {
 public:
  static constexpr std::int64_t kStopCheckSliceNs = 50'000'000;

  // deadline_ns: the longest acceptable gap between two data wake-ups (e.g. 2 periods of the producer).
  // budget_ns: the longest acceptable work time per data cycle (e.g. one producer period).
  DataTriggeredLoop(std::int64_t deadline_ns, std::int64_t budget_ns)
      : deadline_ns_(std::max<std::int64_t>(deadline_ns, 1)),
        budget_ns_(std::max<std::int64_t>(budget_ns, 1)) {}

  // Runs until `stop` is requested or a callback returns false. on_data(const DataCycleInfo&) runs when the
  // waiter reports data; on_timeout(const DataCycleInfo&) when the deadline passes without data.
  template <Waiter W, class OnData, class OnTimeout>
  void run(W& waiter, OnData&& on_data, OnTimeout&& on_timeout, const StopFlag& stop = process_stop_flag()) {
    std::int64_t deadline_at = now_ns() + deadline_ns_;
    std::int64_t last_data_ns = 0;
    while (!stop.requested()) {
      const std::int64_t now = now_ns();
      const std::int64_t remaining = deadline_at - now;
      if (remaining <= 0) {
        ++counters_.deadline_misses;
        DataCycleInfo info{counters_.cycles, now, true, last_data_ns ? now - last_data_ns : 0};
        deadline_at = now + deadline_ns_;  // re-anchor: one miss per deadline, no burst of misses
        if (!invoke_keep_going(on_timeout, info)) return;
        continue;
      }
      if (!waiter.wait_for_ns(std::min(remaining, kStopCheckSliceNs))) continue;
      if (stop.requested()) return;
      const std::int64_t wake = now_ns();
      DataCycleInfo info{counters_.cycles, wake, false, last_data_ns ? wake - last_data_ns : 0};
      last_data_ns = wake;
      deadline_at = wake + deadline_ns_;
      const bool keep_going = invoke_keep_going(on_data, info);
      const std::int64_t work = now_ns() - wake;
      cycle_time_.record(work);
      ++counters_.cycles;
      if (work > budget_ns_) ++counters_.overruns;
      if (!keep_going) return;
    }
  }

  const DataLoopCounters& counters() const noexcept { return counters_; }
  const LatencyHistogram& cycle_time() const noexcept { return cycle_time_; }
  // For the body to record the data's own latency (e.g. now − message publish time).
  LatencyHistogram& latency() noexcept { return latency_; }
  const LatencyHistogram& latency() const noexcept { return latency_; }

 private:
  template <class F>
  static bool invoke_keep_going(F& f, const DataCycleInfo& info) {
    if constexpr (std::is_same_v<std::invoke_result_t<F&, const DataCycleInfo&>, bool>) {
      return f(info);
    } else {
      f(info);
      return true;
    }
  }

  std::int64_t deadline_ns_;
  std::int64_t budget_ns_;
  DataLoopCounters counters_{};
  LatencyHistogram cycle_time_;
  LatencyHistogram latency_;
};

}  // namespace focrt::rt
