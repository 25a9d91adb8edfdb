#include "focrt/rt/latency_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace focrt::rt {
namespace {

// One decade of the layout: values in [start, start * 10) in buckets of `width` starting at `first_index`.
struct Decade {
  std::int64_t start_ns;
  std::int64_t width_ns;
  std::size_t first_index;
};
constexpr std::array<Decade, 5> kDecades{{
    {0, 1'000, 0},
    {100'000, 10'000, 100},
    {1'000'000, 100'000, 190},
    {10'000'000, 1'000'000, 280},
    {100'000'000, 10'000'000, 370},
}};
constexpr std::int64_t kOverflowStartNs = 1'000'000'000;
constexpr std::size_t kOverflowIndex = 460;
static_assert(kOverflowIndex + 1 == LatencyHistogram::kBucketCount);

}  // namespace

std::size_t LatencyHistogram::bucket_index(std::int64_t value_ns) noexcept {
  if (value_ns < 0) return 0;
  if (value_ns >= kOverflowStartNs) return kOverflowIndex;
  for (std::size_t d = kDecades.size(); d-- > 0;) {
    if (value_ns >= kDecades[d].start_ns) {
      return kDecades[d].first_index +
             static_cast<std::size_t>((value_ns - kDecades[d].start_ns) / kDecades[d].width_ns);
    }
  }
  return 0;
}

std::int64_t LatencyHistogram::bucket_lower_ns(std::size_t i) noexcept {
  if (i >= kOverflowIndex) return kOverflowStartNs;
  for (std::size_t d = kDecades.size(); d-- > 0;) {
    if (i >= kDecades[d].first_index) {
      return kDecades[d].start_ns +
             static_cast<std::int64_t>(i - kDecades[d].first_index) * kDecades[d].width_ns;
    }
  }
  return 0;
}

std::int64_t LatencyHistogram::bucket_upper_ns(std::size_t i) noexcept {
  if (i >= kOverflowIndex) return std::numeric_limits<std::int64_t>::max();
  return bucket_lower_ns(i + 1);
}

void LatencyHistogram::record(std::int64_t value_ns) noexcept {
  ++buckets_[bucket_index(value_ns)];
  if (count_ == 0) {
    max_ns_ = value_ns;
    min_ns_ = value_ns;
  } else {
    max_ns_ = std::max(max_ns_, value_ns);
    min_ns_ = std::min(min_ns_, value_ns);
  }
  ++count_;
  sum_ns_ += static_cast<long double>(value_ns);
}

std::int64_t LatencyHistogram::mean_ns() const noexcept {
  if (count_ == 0) return 0;
  return static_cast<std::int64_t>(std::llround(sum_ns_ / static_cast<long double>(count_)));
}

std::int64_t LatencyHistogram::percentile_ns(double q) const noexcept {
  if (count_ == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  rank = std::clamp<std::uint64_t>(rank, 1, count_);
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBucketCount; ++i) {
    seen += buckets_[i];
    if (seen >= rank) {
      if (i == kOverflowIndex) return max_ns_;
      return std::min(bucket_upper_ns(i), max_ns_);
    }
  }
  return max_ns_;
}

void LatencyHistogram::reset() noexcept {
  *this = LatencyHistogram();
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  if (other.count_ == 0) return;
  for (std::size_t i = 0; i < kBucketCount; ++i) buckets_[i] += other.buckets_[i];
  if (count_ == 0) {
    max_ns_ = other.max_ns_;
    min_ns_ = other.min_ns_;
  } else {
    max_ns_ = std::max(max_ns_, other.max_ns_);
    min_ns_ = std::min(min_ns_, other.min_ns_);
  }
  count_ += other.count_;
  sum_ns_ += other.sum_ns_;
}

}  // namespace focrt::rt
