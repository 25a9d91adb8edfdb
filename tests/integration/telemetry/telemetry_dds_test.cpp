// Multi-process DDS tests of the telemetry bridge on the loopback configuration: another process (reliable
// QoS) receives a 1 kHz motor-state stream whole and in order; an independent reader whose types are
// generated from the ROS 2 .msg definitions decodes rt/joint_states into the values the deployment mapping
// implies; so does one without type information (type-name matching, as rmw_cyclonedds), while a reader
// whose annotations change the type identifiers is not matched; a late subscriber gets the latest
// supervisor status and fault; a subscriber that stops reading does not block the bridge's writes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "focrt/rt/clock.hpp"
#include "focrt/telemetry/bridge.hpp"
#include "focrt/test/child_process.hpp"

namespace ft = focrt::telemetry;
namespace fi = focrt::interfaces;

namespace {

using Child = focrt::test::ChildProcess;

constexpr std::uint32_t kDomain = 50;

// A child process whose stdout goes to a file the test reads.

std::string unique_robot(const char* tag) {
  return std::string(tag) + "_" + std::to_string(getpid());
}

ft::BridgeConfig bridge_config(const std::string& robot) {
  ft::BridgeConfig c;
  c.robot = robot;
  c.dds.domain_id = kDomain;
  c.motor_states_hz = 1000.0;  // full rate at 1 kHz
  c.joint_states_hz = 1000.0;
  return c;
}

fi::MotorStates twelve_motor_sample(std::uint64_t seq, std::int64_t t_ns) {
  fi::MotorStates s;
  s.motor_count = 12;
  s.seq = seq;
  s.sample_time_ns = t_ns;
  s.publish_time_ns = t_ns + 20'000;
  for (std::uint32_t i = 0; i < 12; ++i) {
    s.motors[i].id = static_cast<std::uint8_t>(i + 1);
    s.motors[i].mode = fi::MotorMode::kPosition;
    s.motors[i].stale = 0;
    s.motors[i].position_rad = 0.001 * static_cast<double>(seq) + 0.1 * i;
  }
  return s;
}

using focrt::rt::now_ns;

void sleep_until(std::int64_t t_ns) {
  const timespec ts = focrt::rt::to_timespec(t_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// One sample as the stand-in ROS 2 readers print it:
//   JS <sec> <nanosec> <frame_id> <n> {<name> <position> <velocity> <effort>}×n
struct JointStateLine {
  long long sec = 0;
  unsigned long long nanosec = 0;
  std::string frame_id;
  struct Joint {
    std::string name;
    double position = 0, velocity = 0, effort = 0;
  };
  std::vector<Joint> joints;
};

// Every "JS" line of a reader's output, in order.
std::vector<JointStateLine> joint_state_lines(const std::string& output) {
  std::vector<JointStateLine> out;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("JS ", 0) != 0) continue;
    std::istringstream f(line.substr(3));
    JointStateLine js;
    unsigned n = 0;
    f >> js.sec >> js.nanosec >> js.frame_id >> n;
    for (unsigned i = 0; i < n && f; ++i) {
      JointStateLine::Joint j;
      f >> j.name >> j.position >> j.velocity >> j.effort;
      js.joints.push_back(j);
    }
    out.push_back(std::move(js));
  }
  return out;
}

bool wait_subscribers(const ft::Bridge& b, ft::TopicKind kind, std::uint32_t n, double timeout_s) {
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  while (b.subscribers(kind) < n) {
    if (now_ns() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace

TEST(TelemetryDds, SubscriberInAnotherProcessReceivesEveryOneKilohertzSampleInOrder) {
  const std::string robot = unique_robot("seq");
  constexpr std::uint64_t kSamples = 3000;  // 3 s at 1 kHz
  std::string error;
  auto bridge = ft::Bridge::create(bridge_config(robot), &error);
  ASSERT_NE(bridge, nullptr) << error;
  Child sub(
      {FOCRT_TELEMETRY_SUBSCRIBER, "seq", std::to_string(kDomain), robot, std::to_string(kSamples), "20"}, {},
      false);
  ASSERT_TRUE(sub.ok());
  ASSERT_TRUE(sub.wait_for_text("READY", 10.0));
  ASSERT_TRUE(wait_subscribers(*bridge, ft::TopicKind::kMotorStates, 1, 10.0));

  std::int64_t t = now_ns();
  for (std::uint64_t seq = 1; seq <= kSamples; ++seq) {
    t += 1'000'000;
    sleep_until(t);
    bridge->on_motor_states(twelve_motor_sample(seq, t), now_ns());
  }
  EXPECT_EQ(sub.wait_exit(120.0), 0);
  const auto& c = bridge->counters().motor_states;
  EXPECT_EQ(c.published, kSamples);
  EXPECT_EQ(c.write_failures, 0u);
  const std::string expected = "RESULT received " + std::to_string(kSamples) + " first 1 last " +
                               std::to_string(kSamples) + " gaps 0 out_of_order 0 duplicates 0";
  EXPECT_NE(sub.output().find(expected), std::string::npos) << sub.output();
}

TEST(TelemetryDds, IndependentRos2ReaderDecodesJointStatesAsTheDeploymentMapsThem) {
  const std::string robot = unique_robot("ros2");
  ft::BridgeConfig c = bridge_config(robot);
  // MotorStates are in joint units already (interfaces/messages.hpp: the transport alone applies the
  // deployment's direction and gear ratio), so each joint carries its motor's numbers unchanged, in the
  // deployment's joint order.
  struct Joint {
    const char* name;
    std::uint8_t id;
  };
  const Joint joints[] = {{"lf_hip", 1}, {"lf_knee", 2}, {"lf_ankle", 3}};
  for (const Joint& j : joints) c.joints.push_back({j.name, j.id});
  c.frame_id = "base_link";
  std::string error;
  auto bridge = ft::Bridge::create(c, &error);
  ASSERT_NE(bridge, nullptr) << error;
  constexpr int kSamples = 50;
  Child reader({FOCRT_ROS2_JOINT_STATE_READER, std::to_string(kDomain), std::to_string(kSamples), "20"}, {},
               false);
  ASSERT_TRUE(reader.ok());
  ASSERT_TRUE(reader.wait_for_text("READY", 10.0));
  ASSERT_TRUE(wait_subscribers(*bridge, ft::TopicKind::kJointState, 1, 10.0));

  std::int64_t t = now_ns();
  for (int k = 1; k <= kSamples; ++k) {
    fi::MotorStates s;
    s.motor_count = 3;
    s.seq = static_cast<std::uint64_t>(k);
    s.sample_time_ns = t;
    // Motor order differs from the deployment's joint order on purpose.
    const std::uint8_t order[] = {3, 1, 2};
    for (int i = 0; i < 3; ++i) {
      auto& m = s.motors[i];
      m.id = order[i];
      m.position_rad = 0.01 * k + m.id;  // encodes the sample number and the motor
      m.velocity_rad_s = -0.5 * k + m.id;
      m.torque_Nm = 0.02 * k * m.id;
    }
    bridge->on_motor_states(s, now_ns());
    t += 10'000'000;
    sleep_until(t);
  }
  EXPECT_EQ(reader.wait_exit(120.0), 0);

  int decoded = 0;
  for (const JointStateLine& js : joint_state_lines(reader.output())) {
    ASSERT_EQ(js.joints.size(), 3u);
    EXPECT_EQ(js.frame_id, "base_link");
    EXPECT_LT(js.nanosec, 1'000'000'000ull);
    // Wall-clock stamp: within a minute of now (it is the sample time on CLOCK_REALTIME).
    EXPECT_NEAR(static_cast<double>(js.sec), static_cast<double>(std::time(nullptr)), 60.0);
    int k = -1;
    for (std::size_t i = 0; i < js.joints.size(); ++i) {
      const auto& got = js.joints[i];
      const Joint& j = joints[i];
      ASSERT_EQ(got.name, j.name);
      // Recover the sample number from the hip, then check every joint against it.
      if (i == 0) k = static_cast<int>(std::lround((got.position - 1.0) / 0.01));
      EXPECT_NEAR(got.position, 0.01 * k + j.id, 1e-12) << j.name;
      EXPECT_NEAR(got.velocity, -0.5 * k + j.id, 1e-12) << j.name;
      EXPECT_NEAR(got.effort, 0.02 * k * j.id, 1e-12) << j.name;
    }
    EXPECT_EQ(k, decoded + 1) << "samples arrive in order";
    ++decoded;
  }
  EXPECT_EQ(decoded, kSamples);
}

TEST(TelemetryDds, LateSubscriberSeesTheLatestSupervisorStatusAndFault) {
  const std::string robot = unique_robot("late");
  std::string error;
  auto bridge = ft::Bridge::create(bridge_config(robot), &error);
  ASSERT_NE(bridge, nullptr) << error;
  fi::SupervisorStatus s;
  s.state = fi::SupervisorState::kRunning;
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    s.seq = seq;
    s.publish_time_ns = static_cast<std::int64_t>(seq) * 200'000'000;
    bridge->on_supervisor_status(s, now_ns());
  }
  s.seq = 6;
  s.state = fi::SupervisorState::kFault;
  s.fault_reason = fi::FaultReason::kMotorFault;
  s.faulted_motor_id = 7;
  s.fault_code = 33;
  s.fault_time_ns = 1'234;
  s.publish_time_ns = 6 * 200'000'000;
  bridge->on_supervisor_status(s, now_ns());
  ASSERT_EQ(bridge->counters().supervisor_status.published, 6u);

  // Only now does the subscriber start.
  Child late({FOCRT_TELEMETRY_SUBSCRIBER, "late", std::to_string(kDomain), robot, "10"}, {}, false);
  ASSERT_TRUE(late.ok());
  EXPECT_EQ(late.wait_exit(120.0), 0) << late.output();
  EXPECT_NE(late.output().find("STATUS 6 4 1"), std::string::npos) << late.output();  // fault, motor fault
  EXPECT_NE(late.output().find("FAULT 1 7 33"), std::string::npos) << late.output();
}

class StalledSubscriber : public ::testing::TestWithParam<const char*> {};

TEST_P(StalledSubscriber, DoesNotBlockTheBridgesWrites) {
  const std::string robot = unique_robot(GetParam());
  std::string error;
  auto bridge = ft::Bridge::create(bridge_config(robot), &error);
  ASSERT_NE(bridge, nullptr) << error;
  Child stalled({FOCRT_TELEMETRY_SUBSCRIBER, "stall", std::to_string(kDomain), robot, "30", GetParam()}, {},
                false);
  ASSERT_TRUE(stalled.ok());
  ASSERT_TRUE(stalled.wait_for_text("READY", 10.0));
  ASSERT_TRUE(wait_subscribers(*bridge, ft::TopicKind::kMotorStates, 1, 10.0));

  // 5000 samples back to back, far more than any history depth involved.
  constexpr int kSamples = 5000;
  std::int64_t worst_ns = 0;
  const std::int64_t start = now_ns();
  for (int k = 1; k <= kSamples; ++k) {
    const std::int64_t t0 = now_ns();
    bridge->on_motor_states(twelve_motor_sample(static_cast<std::uint64_t>(k), start + k * 1'000'000LL), t0);
    worst_ns = std::max(worst_ns, now_ns() - t0);
  }
  const double total_ms = static_cast<double>(now_ns() - start) * 1e-6;
  // The property: every write completed (none timed out waiting for the stalled reader).
  EXPECT_EQ(bridge->counters().motor_states.published, static_cast<std::uint64_t>(kSamples));
  EXPECT_EQ(bridge->counters().motor_states.write_failures, 0u);
  EXPECT_EQ(bridge->subscribers(ft::TopicKind::kMotorStates), 1u) << "the stalled reader was still there";
  std::printf("[ info ] %s stalled reader: %d writes in %.1f ms, slowest %.1f us\n", GetParam(), kSamples,
              total_ms, static_cast<double>(worst_ns) * 1e-3);
}

INSTANTIATE_TEST_SUITE_P(KeepLastAndKeepAll, StalledSubscriber, ::testing::Values("keep_last", "keep_all"));

namespace {

// Publishes `samples` two-joint JointStates at 100 Hz while `reader` (started with COUNT = samples) reads,
// and returns how many it decoded with the joint names in deployment order.
int joint_states_received_by(const char* reader_binary, int samples, double reader_timeout_s,
                             bool expect_match) {
  const std::string robot = unique_robot("typeid");
  ft::BridgeConfig c = bridge_config(robot);
  c.joints.push_back({"hip", 1});
  c.joints.push_back({"knee", 2});
  std::string error;
  auto bridge = ft::Bridge::create(c, &error);
  EXPECT_NE(bridge, nullptr) << error;
  if (!bridge) return -1;
  Child reader(
      {reader_binary, std::to_string(kDomain), std::to_string(samples), std::to_string(reader_timeout_s)}, {},
      false);
  EXPECT_TRUE(reader.ok());
  EXPECT_TRUE(reader.wait_for_text("READY", 10.0));
  // A matching reader is discovered within seconds on loopback; a non-matching one never is, so the
  // publisher then simply writes into the same window the reader listens in.
  const bool matched = wait_subscribers(*bridge, ft::TopicKind::kJointState, 1, expect_match ? 10.0 : 2.0);
  EXPECT_EQ(matched, expect_match);
  std::int64_t t = now_ns();
  for (int k = 1; k <= samples; ++k) {
    fi::MotorStates s;
    s.motor_count = 2;
    s.seq = static_cast<std::uint64_t>(k);
    s.sample_time_ns = t;
    s.motors[0].id = 1;
    s.motors[0].position_rad = 0.01 * k;
    s.motors[1].id = 2;
    s.motors[1].position_rad = -0.01 * k;
    bridge->on_motor_states(s, now_ns());
    t += 10'000'000;
    sleep_until(t);
  }
  reader.wait_exit(reader_timeout_s + 30.0);
  int decoded = 0;
  for (const JointStateLine& js : joint_state_lines(reader.output())) {
    EXPECT_EQ(js.joints.size(), 2u);
    if (js.joints.size() == 2) {
      EXPECT_EQ(js.joints[0].name, "hip");
      EXPECT_EQ(js.joints[1].name, "knee");
      EXPECT_DOUBLE_EQ(js.joints[1].position, -js.joints[0].position);  // as published: +0.01 k, -0.01 k
    }
    ++decoded;
  }
  return decoded;
}

}  // namespace

// rmw_cyclonedds registers its types without XTypes type information, so Cyclone DDS matches it by type
// name alone: such a reader must receive rt/joint_states too.
TEST(TelemetryDds, Ros2ReaderWithoutTypeInformationReceivesJointStates) {
  constexpr int kSamples = 100;
  EXPECT_EQ(joint_states_received_by(FOCRT_ROS2_JOINT_STATE_READER_TYPELESS, kSamples, 20.0, true), kSamples);
}

// Control: a reader whose types carry @nested / @topic has other type identifiers than the plain rosidl
// types focrt publishes, and Cyclone DDS 0.10 does not match it. If this reader received anything, the
// identity tests above would not be testing the type identifiers at all.
TEST(TelemetryDds, ReaderWithOtherTypeIdentifiersIsNotMatched) {
  EXPECT_EQ(joint_states_received_by(FOCRT_ROS2_JOINT_STATE_READER_NESTED, 200, 4.0, false), 0);
}
