// The bridge's decisions that do not need a second process: rate limiting by sample time, supervisor
// transitions never decimated, version mismatches rejected, and setpoints ignored unless enabled.
#include <gtest/gtest.h>
#include <unistd.h>

#include "focrt/telemetry/bridge.hpp"
#include "focrt/telemetry/endpoint.hpp"

namespace ft = focrt::telemetry;
namespace fi = focrt::interfaces;

namespace {

constexpr std::int64_t kMs = 1'000'000;

ft::BridgeConfig config(const char* tag) {
  ft::BridgeConfig c;
  c.robot = std::string("bridge_") + tag + "_" + std::to_string(getpid());
  c.dds.domain_id = 43;
  c.joints = {{"hip", 1}};
  return c;
}

}  // namespace

TEST(RateLimiter, StreamAtTheConfiguredRatePassesWholeDespiteJitter) {
  ft::RateLimiter r(1000.0);
  int admitted = 0;
  for (int k = 0; k < 1000; ++k) {
    const std::int64_t jitter = (k % 3 - 1) * 50'000;  // ±50 us around a 1 ms grid
    admitted += r.admit(k * kMs + jitter) ? 1 : 0;
  }
  EXPECT_EQ(admitted, 1000);
}

TEST(RateLimiter, LateFirstSampleCostsAtMostOneLaterSample) {
  ft::RateLimiter r(1000.0);
  int admitted = r.admit(900'000) ? 1 : 0;  // the first sample arrives 900 us late
  for (int k = 1; k < 1000; ++k) {
    const std::int64_t jitter = (k % 2 == 0 ? -1 : 1) * 240'000;  // then ±240 us around the grid
    admitted += r.admit(k * kMs + jitter) ? 1 : 0;
  }
  EXPECT_GE(admitted, 999);
}

TEST(RateLimiter, StreamAtTwiceTheRateIsHalved) {
  ft::RateLimiter r(500.0);
  int admitted = 0;
  for (int k = 0; k < 1000; ++k) admitted += r.admit(k * kMs) ? 1 : 0;
  EXPECT_GE(admitted, 500);
  EXPECT_LE(admitted, 501);
}

TEST(RateLimiter, FasterStreamIsThinnedToTheConfiguredAverageRate) {
  ft::RateLimiter r(300.0);
  int admitted = 0;
  for (int k = 0; k < 3000; ++k) admitted += r.admit(k * kMs) ? 1 : 0;  // 3 s at 1 kHz
  EXPECT_NEAR(admitted, 900, 3);                                        // 300 Hz · 3 s
}

TEST(RateLimiter, ZeroRateAdmitsNothing) {
  ft::RateLimiter r(0.0);
  EXPECT_TRUE(r.off());
  EXPECT_FALSE(r.admit(0));
  EXPECT_FALSE(r.admit(10 * kMs));
}

TEST(Bridge, MotorStatesAreDecimatedToTheConfiguredRate) {
  ft::BridgeConfig c = config("decim");
  c.motor_states_hz = 100.0;
  c.joint_states_hz = 0.0;
  std::string error;
  auto b = ft::Bridge::create(c, &error);
  ASSERT_NE(b, nullptr) << error;
  fi::MotorStates s;
  s.motor_count = 1;
  s.motors[0].id = 1;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 kHz
    s.seq = static_cast<std::uint64_t>(k);
    s.sample_time_ns = k * kMs;
    b->on_motor_states(s, k * kMs);
  }
  const auto& ms = b->counters().motor_states;
  EXPECT_EQ(ms.received, 10000u);
  EXPECT_GE(ms.published, 1000u);  // 100 Hz for 10 s, +1 for the sample that opens the schedule
  EXPECT_LE(ms.published, 1001u);
  EXPECT_EQ(ms.decimated, ms.received - ms.published);
  EXPECT_EQ(b->counters().joint_states.published, 0u);  // rate 0 = off
}

TEST(Bridge, SupervisorTransitionIsPublishedEvenBetweenRateSlots) {
  ft::BridgeConfig c = config("ss");
  c.supervisor_status_hz = 1.0;
  std::string error;
  auto b = ft::Bridge::create(c, &error);
  ASSERT_NE(b, nullptr) << error;
  fi::SupervisorStatus s;
  s.state = fi::SupervisorState::kRunning;
  s.publish_time_ns = 0;
  b->on_supervisor_status(s, 0);  // first: published
  s.publish_time_ns = 10 * kMs;
  b->on_supervisor_status(s, 0);  // unchanged, 10 ms later: decimated
  s.publish_time_ns = 20 * kMs;
  s.state = fi::SupervisorState::kFault;
  s.fault_reason = fi::FaultReason::kMotorFault;
  b->on_supervisor_status(s, 0);  // transition: published despite the 1 Hz rate
  const auto& ss = b->counters().supervisor_status;
  EXPECT_EQ(ss.published, 2u);
  EXPECT_EQ(ss.decimated, 1u);
  EXPECT_EQ(b->counters().faults.published, 1u);  // and a fault event
}

TEST(Bridge, SampleWithAnotherLayoutVersionIsRejected) {
  std::string error;
  auto b = ft::Bridge::create(config("ver"), &error);
  ASSERT_NE(b, nullptr) << error;
  fi::MotorStates s;
  s.version = fi::MotorStates::kVersion + 1;
  b->on_motor_states(s, 0);
  EXPECT_EQ(b->counters().motor_states.rejected, 1u);
  EXPECT_EQ(b->counters().motor_states.published, 0u);
}

TEST(Bridge, SetpointsPublishedWhileDisabledAreNeverTaken) {
  ft::BridgeConfig c = config("spoff");
  c.setpoints_enabled = false;
  std::string error;
  auto b = ft::Bridge::create(c, &error);
  ASSERT_NE(b, nullptr) << error;
  EXPECT_FALSE(b->setpoints_enabled());
  auto p = ft::Participant::create(c.dds, &error);
  ASSERT_TRUE(p.has_value()) << error;
  auto w = ft::Writer<focrt_msg_Setpoints>::create(*p, ft::dds_topic_name(ft::TopicKind::kSetpoints, c.robot),
                                                   ft::qos_for(ft::TopicKind::kSetpoints), &error);
  ASSERT_TRUE(w.has_value()) << error;
  EXPECT_FALSE(w->wait_for_readers(1, DDS_MSECS(300)));  // nobody subscribes to setpoints
  focrt_msg_Setpoints sp{};
  sp.seq = 1;
  EXPECT_EQ(w->write(sp), ft::Status::kOk);
  int calls = 0;
  EXPECT_EQ(b->take_setpoints([&](const focrt_msg_Setpoints&) { ++calls; }), 0);
  EXPECT_EQ(calls, 0);
}

TEST(Bridge, SetpointsEnabledAreHandedOver) {
  ft::BridgeConfig c = config("spon");
  c.setpoints_enabled = true;
  std::string error;
  auto b = ft::Bridge::create(c, &error);
  ASSERT_NE(b, nullptr) << error;
  auto p = ft::Participant::create(c.dds, &error);
  ASSERT_TRUE(p.has_value()) << error;
  auto w = ft::Writer<focrt_msg_Setpoints>::create(*p, ft::dds_topic_name(ft::TopicKind::kSetpoints, c.robot),
                                                   ft::qos_for(ft::TopicKind::kSetpoints), &error);
  ASSERT_TRUE(w.has_value()) << error;
  ASSERT_TRUE(w->wait_for_readers(1, DDS_SECS(5)));
  focrt_msg_JointSetpoint j{};
  std::snprintf(j.joint_name, sizeof j.joint_name, "hip");
  j.position_rad = 0.4;
  focrt_msg_Setpoints sp{};
  sp.seq = 9;
  sp.joints = {1, 1, &j, false};
  ASSERT_EQ(w->write(sp), ft::Status::kOk);
  double got = 0.0;
  std::uint64_t seq = 0;
  for (int i = 0; i < 500 && seq == 0; ++i) {
    b->take_setpoints([&](const focrt_msg_Setpoints& s) {
      seq = s.seq;
      if (s.joints._length == 1) got = s.joints._buffer[0].position_rad;
    });
    if (seq == 0) dds_sleepfor(DDS_MSECS(2));
  }
  EXPECT_EQ(seq, 9u);
  EXPECT_EQ(got, 0.4);
}
