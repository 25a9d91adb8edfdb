// The DDS → shared-memory half of the setpoint input: turns one received focrt::msg::Setpoints sample into
// one interfaces::JointSetpoints for focrt-supervisor (joint names resolved to the deployment's motor ids),
// or rejects the whole sample with a reason. A sample is forwarded only if every entry names a deployment
// joint, no joint appears twice, every number is finite and it names at least one joint: a partly valid
// sample is never forwarded in part. Limits are NOT applied here — the supervisor decides clamping (it is
// the one process that owns the deployment's limits for commands); this unit only refuses what cannot be a
// setpoint at all. It never allocates and never touches DDS entities or shared memory.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt/telemetry/convert.hpp"
#include "focrt_msgs.h"

namespace focrt::telemetry {

enum class SetpointRejection : std::uint8_t {
  kNone = 0,        // accepted
  kNoJoints,        // the sample names no joint
  kTooManyJoints,   // more entries than kMaxMotors
  kUnknownJoint,    // a joint name that is not a deployment motors[].joint (or not NUL-terminated)
  kDuplicateJoint,  // the same joint twice
  kNonFinite,       // NaN or infinity in position, velocity or feed-forward torque
};
inline constexpr std::size_t kSetpointRejectionCount = 6;

[[nodiscard]] const char* to_string(SetpointRejection r) noexcept;

struct SetpointInputCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected = 0;
  std::array<std::uint64_t, kSetpointRejectionCount> by_reason{};  // indexed by SetpointRejection
};

class SetpointTranslator {
 public:
  explicit SetpointTranslator(std::vector<JointMapping> joints);

  // Fills `out` (seq and publish_time_ns are left to the caller) and returns kNone, or returns the reason
  // and leaves `out` unusable. `receive_time_ns` (CLOCK_MONOTONIC, this host) is when the sample was taken
  // from DDS: the controller measures the setpoint's age from it. Counted in counters().
  [[nodiscard]] SetpointRejection translate(const focrt_msg_Setpoints& in, std::int64_t receive_time_ns,
                                            interfaces::JointSetpoints& out) noexcept;
  // The offending entry of the last rejection (index into the sample's joints), for the log line.
  [[nodiscard]] std::uint32_t last_rejected_index() const noexcept { return last_index_; }
  [[nodiscard]] const SetpointInputCounters& counters() const noexcept { return counters_; }

 private:
  SetpointRejection reject(SetpointRejection r, std::uint32_t index) noexcept;

  std::vector<JointMapping> joints_;
  SetpointInputCounters counters_;
  std::uint32_t last_index_ = 0;
};

}  // namespace focrt::telemetry
