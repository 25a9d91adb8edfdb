// Conversions from the shared-memory messages to DDS samples: every value passes through unchanged (focrt
// topics and the ROS 2 JointState alike: MotorStates are in joint units, interfaces/messages.hpp, so the
// deployment's direction and gear ratio were applied once, by the transport, and must not be again), stamps
// use the wall clock, and convert() allocates nothing once the converter exists.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "focrt/rt/alloc_guard.hpp"
#include "focrt/telemetry/convert.hpp"

namespace ft = focrt::telemetry;
namespace fi = focrt::interfaces;

namespace {

fi::MotorStates three_motors() {
  fi::MotorStates s;
  s.motor_count = 3;
  s.seq = 4242;
  s.sample_time_ns = 1'000'000'123;
  s.publish_time_ns = 1'000'050'000;
  for (std::uint32_t i = 0; i < 3; ++i) {
    auto& m = s.motors[i];
    m.id = static_cast<std::uint8_t>(i + 1);
    m.mode = fi::MotorMode::kPosition;
    m.fault = static_cast<std::uint8_t>(i == 2 ? 38 : 0);
    m.stale = i == 1 ? 1 : 0;
    m.consecutive_missed_replies = i * 7;
    m.position_rad = 0.5 + i;
    m.velocity_rad_s = -1.25 * (i + 1);
    m.torque_Nm = 0.125 * (i + 1);
    m.q_current_A = 2.0 + i;
    m.d_current_A = -0.5 - i;
    m.voltage_V = 24.0 - i;
    m.motor_temp_C = 40.0 + i;
    m.board_temp_C = 35.0 + i;
    m.reply_time_ns = 1'000'020'000 + i;
  }
  return s;
}

std::vector<ft::JointMapping> leg_joints() {
  return {{"hip", 1}, {"knee", 2}, {"ankle", 3}};
}

}  // namespace

TEST(MotorStatesConverter, CopiesEveryFieldAndAddsJointNamesAndDdsPublishTime) {
  ft::MotorStatesConverter conv(leg_joints());
  const fi::MotorStates in = three_motors();
  const auto& out = conv.convert(in, 1'000'090'000);
  EXPECT_EQ(out.seq, 4242u);
  EXPECT_EQ(out.sample_time_ns, 1'000'000'123);
  EXPECT_EQ(out.publish_time_ns, 1'000'050'000);
  EXPECT_EQ(out.dds_publish_time_ns, 1'000'090'000);
  ASSERT_EQ(out.motors._length, 3u);
  const char* names[] = {"hip", "knee", "ankle"};
  for (std::uint32_t i = 0; i < 3; ++i) {
    const auto& m = out.motors._buffer[i];
    const auto& s = in.motors[i];
    EXPECT_EQ(m.id, s.id);
    EXPECT_EQ(m.mode, 10u);  // moteus position mode
    EXPECT_EQ(m.fault, s.fault);
    EXPECT_EQ(m.stale, s.stale != 0);
    EXPECT_EQ(m.consecutive_missed_replies, s.consecutive_missed_replies);
    EXPECT_STREQ(m.joint_name, names[i]);
    EXPECT_EQ(m.position_rad, s.position_rad);
    EXPECT_EQ(m.velocity_rad_s, s.velocity_rad_s);
    EXPECT_EQ(m.torque_Nm, s.torque_Nm);
    EXPECT_EQ(m.q_current_A, s.q_current_A);
    EXPECT_EQ(m.d_current_A, s.d_current_A);
    EXPECT_EQ(m.voltage_V, s.voltage_V);
    EXPECT_EQ(m.motor_temp_C, s.motor_temp_C);
    EXPECT_EQ(m.board_temp_C, s.board_temp_C);
    EXPECT_EQ(m.reply_time_ns, s.reply_time_ns);
  }
}

TEST(MotorStatesConverter, MotorWithoutDeploymentJointGetsEmptyName) {
  ft::MotorStatesConverter conv({{"hip", 1}});
  const auto& out = conv.convert(three_motors(), 0);
  EXPECT_STREQ(out.motors._buffer[1].joint_name, "");
}

TEST(MotorStatesConverter, MotorCountAboveCapacityIsClampedNotOverrun) {
  ft::MotorStatesConverter conv;
  fi::MotorStates in = three_motors();
  in.motor_count = 1000;
  EXPECT_EQ(conv.convert(in, 0).motors._length, fi::kMaxMotors);
}

TEST(JointStateConverter, CarriesTheJointUnitsOfMotorStatesUnscaled) {
  ft::JointStateConverter conv(leg_joints(), "base");
  const fi::MotorStates in = three_motors();
  const auto& js = conv.convert(in, 0);
  ASSERT_EQ(js.name._length, 3u);
  ASSERT_EQ(js.position._length, 3u);
  ASSERT_EQ(js.velocity._length, 3u);
  ASSERT_EQ(js.effort._length, 3u);
  EXPECT_STREQ(js.name._buffer[0], "hip");
  EXPECT_STREQ(js.name._buffer[1], "knee");
  EXPECT_STREQ(js.name._buffer[2], "ankle");
  EXPECT_STREQ(js.header.frame_id, "base");
  // MotorStates are radians, rad/s and N·m at the joint already: JointState (REP 103 units) is the same
  // numbers, whatever direction and gear the deployment gives the motors.
  for (std::uint32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(js.position._buffer[i], in.motors[i].position_rad) << i;
    EXPECT_EQ(js.velocity._buffer[i], in.motors[i].velocity_rad_s) << i;
    EXPECT_EQ(js.effort._buffer[i], in.motors[i].torque_Nm) << i;
  }
}

TEST(JointStateConverter, JointsFollowDeploymentOrderNotSampleOrder) {
  ft::JointStateConverter conv({{"third", 3}, {"first", 1}});
  const auto& js = conv.convert(three_motors(), 0);
  EXPECT_STREQ(js.name._buffer[0], "third");
  EXPECT_DOUBLE_EQ(js.position._buffer[0], 2.5);
  EXPECT_DOUBLE_EQ(js.position._buffer[1], 0.5);
}

TEST(JointStateConverter, MappedMotorMissingFromSampleReportsNaN) {
  ft::JointStateConverter conv({{"hip", 1}, {"ghost", 99}});
  const auto& js = conv.convert(three_motors(), 0);
  EXPECT_TRUE(std::isnan(js.position._buffer[1]));
  EXPECT_TRUE(std::isnan(js.velocity._buffer[1]));
  EXPECT_TRUE(std::isnan(js.effort._buffer[1]));
}

TEST(JointStateConverter, StampIsSampleTimeOnTheWallClock) {
  ft::JointStateConverter conv(leg_joints());
  fi::MotorStates in = three_motors();
  in.sample_time_ns = 5'250'000'000;                      // 5.25 s monotonic
  const std::int64_t offset = 1'700'000'000'000'000'000;  // realtime − monotonic
  const auto& js = conv.convert(in, offset);
  // 1'700'000'005.25 s
  EXPECT_EQ(js.header.stamp.sec, 1'700'000'005);
  EXPECT_EQ(js.header.stamp.nanosec, 250'000'000u);
}

TEST(ToRosTime, NegativeTimeKeepsNanosecInRange) {
  const auto t = ft::to_ros_time(-1'500'000'000);  // −1.5 s = −2 s + 0.5 s
  EXPECT_EQ(t.sec, -2);
  EXPECT_EQ(t.nanosec, 500'000'000u);
}

TEST(Converters, ConvertAllocatesNothingAfterConstruction) {
  ft::MotorStatesConverter ms(leg_joints());
  ft::JointStateConverter js(leg_joints(), "base");
  ft::MotorCommandsConverter mc;
  ft::SupervisorStatusConverter ss;
  ft::LoopStatsConverter ls;
  ft::FaultDetector fd;
  fi::MotorStates in = three_motors();
  fi::MotorCommands cmd;
  cmd.motor_count = 3;
  fi::SupervisorStatus status;
  status.motor_count = 3;
  fi::LoopStats stats;
  focrt::rt::AllocationGuard guard;
  for (int k = 0; k < 100; ++k) {
    in.seq += 1;
    in.motors[0].position_rad += 0.01;
    (void)ms.convert(in, k);
    (void)js.convert(in, k);
    (void)mc.convert(cmd, k);
    (void)ss.convert(status, k);
    (void)ls.convert(stats, k);
    (void)fd.on_motor_states(in, k);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(MotorCommandsConverter, CopiesCommandsAndSourceTimes) {
  fi::MotorCommands in;
  in.motor_count = 2;
  in.seq = 7;
  in.source_seq = 6;
  in.source_sample_time_ns = 111;
  in.publish_time_ns = 222;
  in.motors[1].id = 5;
  in.motors[1].mode = fi::MotorMode::kPosition;
  in.motors[1].limited = 1;
  in.motors[1].position_rad = 0.75;
  in.motors[1].kp_scale = 0.5;
  in.motors[1].watchdog_timeout_s = 0.1;
  ft::MotorCommandsConverter conv;
  const auto& out = conv.convert(in, 333);
  EXPECT_EQ(out.seq, 7u);
  EXPECT_EQ(out.source_seq, 6u);
  EXPECT_EQ(out.source_sample_time_ns, 111);
  EXPECT_EQ(out.publish_time_ns, 222);
  EXPECT_EQ(out.dds_publish_time_ns, 333);
  ASSERT_EQ(out.motors._length, 2u);
  EXPECT_EQ(out.motors._buffer[1].id, 5u);
  EXPECT_EQ(out.motors._buffer[1].mode, 10u);
  EXPECT_TRUE(out.motors._buffer[1].limited);
  EXPECT_EQ(out.motors._buffer[1].position_rad, 0.75);
  EXPECT_EQ(out.motors._buffer[1].kp_scale, 0.5);
  EXPECT_EQ(out.motors._buffer[1].watchdog_timeout_s, 0.1);
}

TEST(SupervisorStatusConverter, CarriesTheSetpointClampReport) {
  fi::SupervisorStatus in;
  in.motor_count = 2;
  in.setpoints_vetted = 30;
  in.setpoints_clamped = 4;
  in.setpoints_rejected = 1;
  in.last_setpoint_clamp_motor_id = 2;
  in.last_setpoint_clamp_field = fi::SetpointField::kPosition;
  in.last_setpoint_clamp_requested = 3.5;
  in.last_setpoint_clamp_applied = 2.8;
  in.motors[1].id = 2;
  in.motors[1].flags = fi::kFlagSetpointClamped;
  ft::SupervisorStatusConverter c;
  const focrt_msg_SupervisorStatus& out = c.convert(in, 0);
  EXPECT_EQ(out.setpoints_vetted, 30u);
  EXPECT_EQ(out.setpoints_clamped, 4u);
  EXPECT_EQ(out.setpoints_rejected, 1u);
  EXPECT_EQ(out.last_setpoint_clamp_motor_id, 2);
  EXPECT_EQ(out.last_setpoint_clamp_field, 1);
  EXPECT_EQ(out.last_setpoint_clamp_requested, 3.5);
  EXPECT_EQ(out.last_setpoint_clamp_applied, 2.8);
  ASSERT_EQ(out.motors._length, 2u);
  EXPECT_EQ(out.motors._buffer[1].flags, 1u << 8);
}

TEST(LoopStatsConverter, ProcessNameWithoutTerminatorIsBoundedAndTerminated) {
  fi::LoopStats in;
  std::memset(in.process.data(), 'x', in.process.size());  // no NUL inside the shm array
  in.overruns = 3;
  in.wake_latency.p99_ns = 12345;
  in.cycle_time_buckets[4] = 9;
  ft::LoopStatsConverter conv;
  const auto& out = conv.convert(in, 0);
  EXPECT_EQ(std::strlen(out.process), sizeof(out.process) - 1);
  EXPECT_EQ(out.overruns, 3u);
  EXPECT_EQ(out.wake_latency.p99_ns, 12345);
  EXPECT_EQ(out.cycle_time_buckets._length, in.cycle_time_buckets.size());
  EXPECT_EQ(out.cycle_time_buckets._buffer[4], 9u);
}

TEST(FaultDetector, ReportsAMotorFaultOnceWhenItAppears) {
  ft::FaultDetector fd;
  fi::MotorStates in = three_motors();
  in.motors[2].fault = 0;
  EXPECT_EQ(fd.on_motor_states(in, 10), nullptr);
  in.motors[2].fault = 38;  // over-temperature
  const auto* ev = fd.on_motor_states(in, 20);
  ASSERT_NE(ev, nullptr);
  EXPECT_EQ(ev->motor_id, 3u);
  EXPECT_EQ(ev->fault_code, 38u);
  EXPECT_EQ(ev->source, 0u);
  EXPECT_EQ(ev->seq, 1u);
  EXPECT_EQ(fd.on_motor_states(in, 30), nullptr);  // unchanged: no new event
}

TEST(FaultDetector, ReportsSupervisorFaultWithReasonAndMotor) {
  ft::FaultDetector fd;
  fi::SupervisorStatus st;
  st.state = fi::SupervisorState::kRunning;
  EXPECT_EQ(fd.on_supervisor_status(st, 1), nullptr);
  st.state = fi::SupervisorState::kFault;
  st.fault_reason = fi::FaultReason::kHeartbeatTimeout;
  st.fault_time_ns = 777;
  const auto* ev = fd.on_supervisor_status(st, 2);
  ASSERT_NE(ev, nullptr);
  EXPECT_EQ(ev->source, 1u);
  EXPECT_EQ(ev->fault_reason, 3u);
  EXPECT_EQ(ev->supervisor_state, 4u);
  EXPECT_EQ(ev->time_ns, 777);
  EXPECT_EQ(fd.on_supervisor_status(st, 3), nullptr);
}
