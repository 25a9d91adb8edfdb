#include "focrt/telemetry/setpoints.hpp"

#include <cmath>
#include <cstring>
#include <utility>

namespace focrt::telemetry {

const char* to_string(SetpointRejection r) noexcept {
  switch (r) {
    case SetpointRejection::kNone:
      return "accepted";
    case SetpointRejection::kNoJoints:
      return "no joints";
    case SetpointRejection::kTooManyJoints:
      return "more joints than the robot has motors";
    case SetpointRejection::kUnknownJoint:
      return "unknown joint name";
    case SetpointRejection::kDuplicateJoint:
      return "joint named twice";
    case SetpointRejection::kNonFinite:
      return "non-finite value";
  }
  return "?";
}

SetpointTranslator::SetpointTranslator(std::vector<JointMapping> joints) : joints_(std::move(joints)) {}

SetpointRejection SetpointTranslator::reject(SetpointRejection r, std::uint32_t index) noexcept {
  ++counters_.rejected;
  ++counters_.by_reason[static_cast<std::size_t>(r)];
  last_index_ = index;
  return r;
}

SetpointRejection SetpointTranslator::translate(const focrt_msg_Setpoints& in, std::int64_t receive_time_ns,
                                                interfaces::JointSetpoints& out) noexcept {
  const std::uint32_t n = in.joints._length;
  if (n == 0 || in.joints._buffer == nullptr) return reject(SetpointRejection::kNoJoints, 0);
  if (n > interfaces::kMaxMotors) return reject(SetpointRejection::kTooManyJoints, n - 1);
  out = interfaces::JointSetpoints{};
  std::array<bool, interfaces::kMaxMotors> used{};
  for (std::uint32_t k = 0; k < n; ++k) {
    const focrt_msg_JointSetpoint& j = in.joints._buffer[k];
    // Cyclone's bounded string is a fixed array; never trust it to be terminated.
    const std::size_t len = strnlen(j.joint_name, sizeof j.joint_name);
    std::size_t found = joints_.size();
    if (len < sizeof j.joint_name) {
      for (std::size_t m = 0; m < joints_.size(); ++m) {
        if (joints_[m].joint_name.size() == len &&
            std::memcmp(joints_[m].joint_name.data(), j.joint_name, len) == 0) {
          found = m;
          break;
        }
      }
    }
    if (found == joints_.size() || found >= interfaces::kMaxMotors)
      return reject(SetpointRejection::kUnknownJoint, k);
    if (used[found]) return reject(SetpointRejection::kDuplicateJoint, k);
    used[found] = true;
    if (!std::isfinite(j.position_rad) || !std::isfinite(j.velocity_rad_s) ||
        !std::isfinite(j.feedforward_torque_Nm)) {
      return reject(SetpointRejection::kNonFinite, k);
    }
    interfaces::JointSetpoint& o = out.joints[k];
    o.motor_id = joints_[found].motor_id;
    o.position_rad = j.position_rad;
    o.velocity_rad_s = j.velocity_rad_s;
    o.feedforward_torque_Nm = j.feedforward_torque_Nm;
  }
  out.joint_count = n;
  out.source_seq = in.seq;
  out.source_publish_time_ns = in.publish_time_ns;
  out.receive_time_ns = receive_time_ns;
  ++counters_.accepted;
  return SetpointRejection::kNone;
}

}  // namespace focrt::telemetry
