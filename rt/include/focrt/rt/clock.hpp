// Host time: CLOCK_MONOTONIC in nanoseconds, the one clock every focrt message and loop uses. RT-safe
// (clock_gettime is a vDSO call on Linux, no syscall, no allocation).
#pragma once

#include <cstdint>
#include <ctime>

namespace focrt::rt {

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000;

// RT: current CLOCK_MONOTONIC time in ns.
inline std::int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

inline timespec to_timespec(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerSecond);
  return ts;
}

}  // namespace focrt::rt
