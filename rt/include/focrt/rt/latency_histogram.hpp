// LatencyHistogram: fixed buckets for loop latencies and cycle times, with percentiles. It allocates nothing
// after construction (the buckets are a member array), so RT loops record into it every cycle; it never
// stores samples, so percentiles are bucket-resolution estimates with the error bound below.
//
// Bucket layout (461 buckets), HDR-style decades with linear sub-buckets:
//   [0, 100 us)      100 buckets of 1 us
//   [100 us, 1 ms)    90 buckets of 10 us
//   [1 ms, 10 ms)     90 buckets of 100 us
//   [10 ms, 100 ms)   90 buckets of 1 ms
//   [100 ms, 1 s)     90 buckets of 10 ms
//   [1 s, inf)         1 overflow bucket
// Negative samples count in the first bucket. percentile(q) uses the nearest-rank definition (the smallest
// recorded value v such that at least ceil(q·n) samples are <= v) and reports the upper edge of the bucket
// holding that sample, capped at the exact maximum. Error bound: 0 <= reported − true <= bucket width, i.e.
// at most 1 us below 100 us and at most 10 % of the value above (the ratio width/lower edge is 1/10 at the
// start of each decade). Overflow-bucket percentiles report the exact max. max() and min() are exact.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace focrt::rt {

class LatencyHistogram {
 public:
  static constexpr std::size_t kBucketCount = 461;

  // RT: O(1), no allocation.
  void record(std::int64_t value_ns) noexcept;

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t max_ns() const noexcept { return count_ ? max_ns_ : 0; }
  std::int64_t min_ns() const noexcept { return count_ ? min_ns_ : 0; }
  std::int64_t mean_ns() const noexcept;
  // q in [0, 1]; returns 0 when empty.
  std::int64_t percentile_ns(double q) const noexcept;

  void reset() noexcept;
  // Adds another histogram's samples (both have the same fixed layout).
  void merge(const LatencyHistogram& other) noexcept;

  const std::array<std::uint64_t, kBucketCount>& buckets() const noexcept { return buckets_; }
  static std::size_t bucket_index(std::int64_t value_ns) noexcept;
  // [lower, upper) of bucket i in ns; the overflow bucket's upper edge is INT64_MAX.
  static std::int64_t bucket_lower_ns(std::size_t i) noexcept;
  static std::int64_t bucket_upper_ns(std::size_t i) noexcept;

 private:
  std::array<std::uint64_t, kBucketCount> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = 0;
  long double sum_ns_ = 0.0L;
};

}  // namespace focrt::rt
