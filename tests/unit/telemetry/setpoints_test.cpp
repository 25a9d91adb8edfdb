// The DDS → shared-memory setpoint translation of focrt-telemetry: accepted samples keep their numbers and
// get the deployment's motor ids; anything that cannot be a setpoint (no joint, unknown or repeated joint,
// unterminated name, non-finite value) is rejected whole with its reason and counted, never forwarded in
// part; limits are left to the supervisor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "focrt/rt/alloc_guard.hpp"
#include "focrt/telemetry/convert.hpp"
#include "focrt/telemetry/setpoints.hpp"

namespace ft = focrt::telemetry;
namespace fi = focrt::interfaces;

namespace {

std::vector<ft::JointMapping> leg() {
  return {{"hip", 1}, {"knee", 2}};
}

struct Sample {
  std::vector<focrt_msg_JointSetpoint> joints;
  focrt_msg_Setpoints msg{};
  Sample& add(const char* name, double pos, double vel = 0.0, double ff = 0.0) {
    focrt_msg_JointSetpoint j{};
    std::snprintf(j.joint_name, sizeof j.joint_name, "%s", name);
    j.position_rad = pos;
    j.velocity_rad_s = vel;
    j.feedforward_torque_Nm = ff;
    joints.push_back(j);
    return *this;
  }
  const focrt_msg_Setpoints& get(std::uint64_t seq = 1) {
    msg.seq = seq;
    msg.publish_time_ns = 123;
    msg.joints._length = msg.joints._maximum = static_cast<std::uint32_t>(joints.size());
    msg.joints._buffer = joints.empty() ? nullptr : joints.data();
    msg.joints._release = false;
    return msg;
  }
};

}  // namespace

TEST(SetpointTranslator, AcceptedSampleKeepsItsNumbersAndGetsTheDeploymentMotorIds) {
  ft::SetpointTranslator t(leg());
  Sample s;
  s.add("knee", 1.25, -0.5, 0.1).add("hip", -0.3);
  fi::JointSetpoints out;
  ASSERT_EQ(t.translate(s.get(42), 9'000, out), ft::SetpointRejection::kNone);
  ASSERT_EQ(out.joint_count, 2u);
  EXPECT_EQ(out.version, fi::JointSetpoints::kVersion);
  EXPECT_EQ(out.source_seq, 42u);
  EXPECT_EQ(out.source_publish_time_ns, 123);
  EXPECT_EQ(out.receive_time_ns, 9'000);
  EXPECT_EQ(out.joints[0].motor_id, 2);
  EXPECT_EQ(out.joints[0].position_rad, 1.25);
  EXPECT_EQ(out.joints[0].velocity_rad_s, -0.5);
  EXPECT_EQ(out.joints[0].feedforward_torque_Nm, 0.1);
  EXPECT_EQ(out.joints[1].motor_id, 1);
  EXPECT_EQ(out.joints[1].position_rad, -0.3);
  EXPECT_EQ(t.counters().accepted, 1u);
}

TEST(SetpointTranslator, OutOfRangeValuesAreForwardedForTheSupervisorToClamp) {
  ft::SetpointTranslator t(leg());
  Sample s;
  s.add("hip", 100.0, 500.0, 50.0);
  fi::JointSetpoints out;
  ASSERT_EQ(t.translate(s.get(), 0, out), ft::SetpointRejection::kNone);
  EXPECT_EQ(out.joints[0].position_rad, 100.0);
}

TEST(SetpointTranslator, UnknownJointRejectsTheWholeSample) {
  ft::SetpointTranslator t(leg());
  Sample s;
  s.add("hip", 0.1).add("ankle", 0.2);
  fi::JointSetpoints out;
  EXPECT_EQ(t.translate(s.get(), 0, out), ft::SetpointRejection::kUnknownJoint);
  EXPECT_EQ(t.last_rejected_index(), 1u);
  EXPECT_EQ(t.counters().rejected, 1u);
  EXPECT_EQ(t.counters().accepted, 0u);
  EXPECT_EQ(t.counters().by_reason[static_cast<std::size_t>(ft::SetpointRejection::kUnknownJoint)], 1u);
}

TEST(SetpointTranslator, JointNamedTwiceIsRejected) {
  ft::SetpointTranslator t(leg());
  Sample s;
  s.add("knee", 0.1).add("knee", 0.2);
  fi::JointSetpoints out;
  EXPECT_EQ(t.translate(s.get(), 0, out), ft::SetpointRejection::kDuplicateJoint);
}

TEST(SetpointTranslator, NonFiniteValueInAnyFieldIsRejected) {
  ft::SetpointTranslator t(leg());
  fi::JointSetpoints out;
  Sample a, b, c;
  a.add("hip", std::nan(""));
  b.add("hip", 0.0, INFINITY);
  c.add("hip", 0.0, 0.0, -INFINITY);
  EXPECT_EQ(t.translate(a.get(), 0, out), ft::SetpointRejection::kNonFinite);
  EXPECT_EQ(t.translate(b.get(), 0, out), ft::SetpointRejection::kNonFinite);
  EXPECT_EQ(t.translate(c.get(), 0, out), ft::SetpointRejection::kNonFinite);
  EXPECT_EQ(t.counters().rejected, 3u);
}

TEST(SetpointTranslator, SampleWithoutJointsIsRejected) {
  ft::SetpointTranslator t(leg());
  Sample s;
  fi::JointSetpoints out;
  EXPECT_EQ(t.translate(s.get(), 0, out), ft::SetpointRejection::kNoJoints);
}

TEST(SetpointTranslator, MoreEntriesThanMotorCapacityAreRejectedNotOverrun) {
  ft::SetpointTranslator t(leg());
  Sample s;
  for (std::size_t i = 0; i < fi::kMaxMotors + 1; ++i) s.add("hip", 0.0);
  fi::JointSetpoints out;
  EXPECT_EQ(t.translate(s.get(), 0, out), ft::SetpointRejection::kTooManyJoints);
}

TEST(SetpointTranslator, UnterminatedJointNameIsRejectedAsUnknown) {
  std::vector<ft::JointMapping> joints = leg();
  focrt_msg_JointSetpoint j{};
  std::memset(j.joint_name, 'h', sizeof j.joint_name);  // no NUL anywhere
  joints.push_back({std::string(sizeof j.joint_name, 'h'), 3});
  ft::SetpointTranslator t(joints);
  focrt_msg_Setpoints msg{};
  msg.joints._length = msg.joints._maximum = 1;
  msg.joints._buffer = &j;
  fi::JointSetpoints out;
  EXPECT_EQ(t.translate(msg, 0, out), ft::SetpointRejection::kUnknownJoint);
}

TEST(SetpointTranslator, TranslateAllocatesNothing) {
  ft::SetpointTranslator t(leg());
  Sample s;
  s.add("knee", 0.5).add("hip", 0.2);
  const focrt_msg_Setpoints& msg = s.get();
  fi::JointSetpoints out;
  focrt::rt::AllocationGuard guard;
  for (int k = 0; k < 100; ++k) (void)t.translate(msg, k, out);
  EXPECT_EQ(guard.allocations(), 0u);
}
