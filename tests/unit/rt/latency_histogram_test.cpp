#include "focrt/rt/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "focrt/rt/alloc_guard.hpp"
#include "focrt/rt/loop_stats.hpp"

namespace focrt::rt {
namespace {

// Independent nearest-rank percentile of the raw samples.
std::int64_t nearest_rank(std::vector<std::int64_t> v, double q) {
  std::sort(v.begin(), v.end());
  auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  rank = std::clamp<std::size_t>(rank, 1, v.size());
  return v[rank - 1];
}

// The documented bound: 1 us below 100 us, otherwise 10 % of the value (bucket width / lower edge).
std::int64_t allowed_error_ns(std::int64_t true_ns) {
  if (true_ns < 100'000) return 1'000;
  return true_ns / 10 + 1;
}

void expect_percentiles_within_bound(const std::vector<std::int64_t>& samples) {
  LatencyHistogram h;
  for (std::int64_t s : samples) h.record(s);
  for (double q : {0.5, 0.9, 0.99, 0.999, 1.0}) {
    const std::int64_t truth = nearest_rank(samples, q);
    const std::int64_t got = h.percentile_ns(q);
    EXPECT_GE(got, truth) << "q=" << q;
    EXPECT_LE(got - truth, allowed_error_ns(truth)) << "q=" << q << " truth=" << truth;
  }
  EXPECT_EQ(h.max_ns(), *std::max_element(samples.begin(), samples.end()));
  EXPECT_EQ(h.min_ns(), *std::min_element(samples.begin(), samples.end()));
  EXPECT_EQ(h.count(), samples.size());
}

TEST(LatencyHistogram, PercentilesOfMicrosecondSamplesAreWithinOneMicrosecond) {
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<std::int64_t> d(0, 99'999);
  std::vector<std::int64_t> v(20'000);
  for (auto& x : v) x = d(rng);
  expect_percentiles_within_bound(v);
}

TEST(LatencyHistogram, PercentilesOfHeavyTailedSamplesAreWithinTenPercent) {
  std::mt19937_64 rng(2);
  std::lognormal_distribution<double> d(std::log(30'000.0), 1.5);  // median 30 us, tail into 10s of ms
  std::vector<std::int64_t> v(50'000);
  for (auto& x : v) x = std::min<std::int64_t>(static_cast<std::int64_t>(d(rng)), 2'000'000'000);
  expect_percentiles_within_bound(v);
}

TEST(LatencyHistogram, BucketsAreContiguousAndWidthsMatchTheDocumentedLayout) {
  EXPECT_EQ(LatencyHistogram::bucket_lower_ns(0), 0);
  for (std::size_t i = 0; i + 1 < LatencyHistogram::kBucketCount; ++i) {
    const std::int64_t lo = LatencyHistogram::bucket_lower_ns(i);
    const std::int64_t hi = LatencyHistogram::bucket_upper_ns(i);
    ASSERT_LT(lo, hi) << i;
    EXPECT_EQ(LatencyHistogram::bucket_index(lo), i);
    EXPECT_EQ(LatencyHistogram::bucket_index(hi - 1), i);
    const std::int64_t width = hi - lo;
    if (lo < 100'000) {
      EXPECT_EQ(width, 1'000) << i;
    } else {
      EXPECT_LE(width * 10, lo) << i;  // width <= 10 % of the lower edge
    }
  }
  EXPECT_EQ(LatencyHistogram::bucket_index(5'000'000'000), LatencyHistogram::kBucketCount - 1);
  EXPECT_EQ(LatencyHistogram::bucket_index(-5), 0u);
}

TEST(LatencyHistogram, MergeEqualsRecordingEverySampleInOne) {
  LatencyHistogram a, b, all;
  for (std::int64_t i = 0; i < 1000; ++i) {
    (i % 2 ? a : b).record(i * 977);
    all.record(i * 977);
  }
  a.merge(b);
  EXPECT_EQ(a.buckets(), all.buckets());
  EXPECT_EQ(a.percentile_ns(0.99), all.percentile_ns(0.99));
  EXPECT_EQ(a.max_ns(), all.max_ns());
  EXPECT_EQ(a.mean_ns(), all.mean_ns());
}

TEST(LatencyHistogram, RecordingAllocatesNothing) {
  LatencyHistogram h;
  AllocationGuard guard;
  for (std::int64_t i = 0; i < 100'000; ++i) h.record(i * 31);
  volatile std::int64_t p = h.percentile_ns(0.999);
  (void)p;
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace focrt::rt


namespace focrt::rt {
namespace {

TEST(LoopStats, CarriesTheHistogramAndItsPercentiles) {
  LatencyHistogram wake, cycle;
  for (std::int64_t i = 1; i <= 1000; ++i) {
    wake.record(i * 1000);  // 1..1000 us
    cycle.record(i * 100);
  }
  interfaces::LoopStats s;
  fill_loop_stats(s, "focrt-a-very-long-process-name-that-does-not-fit", wake, cycle, true);
  EXPECT_EQ(s.process[interfaces::kProcessNameCapacity - 1], '\0');
  EXPECT_EQ(std::string(s.process.data()).size(), interfaces::kProcessNameCapacity - 1);
  EXPECT_EQ(s.wake_latency.count, 1000u);
  EXPECT_EQ(s.wake_latency.max_ns, 1'000'000);
  EXPECT_EQ(s.wake_latency.p50_ns, wake.percentile_ns(0.5));
  EXPECT_GE(s.wake_latency.p99_ns, 990'000);  // true nearest-rank p99 is 990 us
  std::uint64_t total = 0;
  for (auto b : s.cycle_time_buckets) total += b;
  EXPECT_EQ(total, 1000u);
  EXPECT_EQ(s.realtime, 1);
}

}  // namespace
}  // namespace focrt::rt
