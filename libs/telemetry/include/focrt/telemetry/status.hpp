// Result codes of the telemetry layer. Every call on the publish path returns one of these instead of
// throwing: the bridge counts failures and carries on, it never stops bridging because one write failed.
// This unit must never allocate or log.
#pragma once

#include <cstdint>

namespace focrt::telemetry {

enum class Status : std::int8_t {
  kOk = 0,
  kError,               // unspecified Cyclone error
  kBadArgument,         // a sample or entity the call cannot use
  kTimeout,             // a reliable write blocked past max_blocking_time, or a wait timed out
  kNoData,              // nothing to take
  kOutOfResources,      // history or resource limits full
  kPreconditionNotMet,  // e.g. the entity is gone
};

// Maps a Cyclone dds_return_t (negative = error) to a Status; non-negative values are kOk.
[[nodiscard]] Status status_from_dds(std::int32_t dds_return) noexcept;
[[nodiscard]] const char* to_string(Status status) noexcept;

}  // namespace focrt::telemetry
