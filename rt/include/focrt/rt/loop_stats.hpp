// Fills the LoopStats message (interfaces/) from a loop's counters and histograms, so every RT process
// reports its health the same way. Header-only; RT-safe (fixed-size copies, no allocation), meant to run a
// few times per second from the loop itself.
#pragma once

#include <algorithm>
#include <cstring>
#include <string_view>

#include "focrt/interfaces/messages.hpp"
#include "focrt/rt/latency_histogram.hpp"

namespace focrt::rt {

static_assert(LatencyHistogram::kBucketCount == interfaces::kLoopStatsHistogramBuckets);

inline interfaces::LatencySummary summarize(const LatencyHistogram& h) noexcept {
  interfaces::LatencySummary s;
  s.count = h.count();
  s.p50_ns = h.percentile_ns(0.5);
  s.p99_ns = h.percentile_ns(0.99);
  s.p999_ns = h.percentile_ns(0.999);
  s.max_ns = h.max_ns();
  s.mean_ns = h.mean_ns();
  return s;
}

// RT: everything but seq/publish_time_ns/pid/period/counters, which the caller sets.
inline void fill_loop_stats(interfaces::LoopStats& out, std::string_view process,
                            const LatencyHistogram& wake_latency, const LatencyHistogram& cycle_time,
                            bool realtime) noexcept {
  out.version = interfaces::LoopStats::kVersion;
  out.process.fill('\0');
  std::memcpy(out.process.data(), process.data(), std::min(process.size(), out.process.size() - 1));
  out.realtime = realtime ? 1 : 0;
  out.wake_latency = summarize(wake_latency);
  out.cycle_time = summarize(cycle_time);
  std::copy(cycle_time.buckets().begin(), cycle_time.buckets().end(), out.cycle_time_buckets.begin());
}

}  // namespace focrt::rt
