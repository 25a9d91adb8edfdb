// What every focrt RT process says about its loop: LoopStats samples (filled from the loop's counters and
// histograms) and one machine-readable exit line that the integration tests parse:
//   <process>: exit: cycles=N overruns=N missed_periods=N deadline_misses=N dropped=N loop_allocations=N
//   realtime=0|1
// loop_allocations counts heap allocations by the loop thread after activation (rt::AllocationGuard; -1 when
// the binary was built without FOCRT_APP_ALLOC_GUARD). fill_loop_stats() is RT-safe (no allocation; it
// walks the histogram once for its percentiles); the exit line is not (stdio).
#pragma once

#include <unistd.h>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "focrt/interfaces/messages.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/loop_stats.hpp"

namespace focrt::stack_tools {

struct LoopFigures {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t missed_periods = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t dropped_samples = 0;
  bool realtime = false;
  std::int64_t period_ns = 0;
};

using rt::summarize;  // rt/loop_stats.hpp: one LatencySummary from a histogram

// RT: fills `out` completely (seq is the caller's).
inline void fill_loop_stats(interfaces::LoopStats& out, std::string_view process, const LoopFigures& f,
                            const rt::LatencyHistogram& wake, const rt::LatencyHistogram& cycle) noexcept {
  out.version = interfaces::LoopStats::kVersion;
  out.pid = static_cast<std::uint32_t>(::getpid());
  out.process.fill('\0');
  const std::size_t n = process.size() < out.process.size() - 1 ? process.size() : out.process.size() - 1;
  std::memcpy(out.process.data(), process.data(), n);
  out.publish_time_ns = rt::now_ns();
  out.period_ns = f.period_ns;
  out.cycles = f.cycles;
  out.overruns = f.overruns;
  out.missed_periods = f.missed_periods;
  out.deadline_misses = f.deadline_misses;
  out.dropped_samples = f.dropped_samples;
  out.realtime = f.realtime ? 1 : 0;
  out.wake_latency = summarize(wake);
  out.cycle_time = summarize(cycle);
  static_assert(interfaces::kLoopStatsHistogramBuckets == rt::LatencyHistogram::kBucketCount);
  out.cycle_time_buckets = cycle.buckets();
}

inline void print_exit_line(std::FILE* f, std::string_view process, const LoopFigures& l,
                            long long loop_allocations) {
  std::fprintf(f,
               "%.*s: exit: cycles=%llu overruns=%llu missed_periods=%llu deadline_misses=%llu dropped=%llu "
               "loop_allocations=%lld realtime=%d\n",
               static_cast<int>(process.size()), process.data(), static_cast<unsigned long long>(l.cycles),
               static_cast<unsigned long long>(l.overruns), static_cast<unsigned long long>(l.missed_periods),
               static_cast<unsigned long long>(l.deadline_misses),
               static_cast<unsigned long long>(l.dropped_samples), loop_allocations, l.realtime ? 1 : 0);
  std::fflush(f);
}

}  // namespace focrt::stack_tools
