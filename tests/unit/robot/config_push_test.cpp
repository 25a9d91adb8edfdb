// The firmware configuration push. ConfigPusher: set then read back each key, in order; errors and
// mismatches fail naming the motor; a missing reply is retried, then fails. ConfigPush, the step
// focrt-supervisor runs: against a fake transport whose controllers keep their configuration in the
// firmware's own table (fw::config_set / fw::config_get, the code behind the firmware's `conf set/get`),
// every key of every motor ends up in its controller, stop commands answer every MotorStates meanwhile,
// and a refused key, a controller that does not answer, a transport that does not reply and a cut-short
// push each end in the safe state with an error naming the motor and the line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "focrt/fw/config.hpp"
#include "focrt/fw/derived.hpp"
#include "focrt/robot/config_push.hpp"
#include "test_util.hpp"

namespace fr = focrt::robot;
namespace fi = focrt::interfaces;

TEST(RobotConfigPusher, SetsAndReadsBackEveryKeyOfEveryMotor) {
  const auto d = robot_test::load("sim_leg.yaml");
  fr::ConfigPusher p(d, {});
  std::size_t expected = 0;
  for (const auto& m : d.motors) expected += m.firmware.size();
  ASSERT_EQ(p.items(), expected);
  std::size_t sets = 0, gets = 0;
  std::int64_t now = 0;
  while (!p.done() && !p.failed()) {
    auto r = p.poll(now);
    ASSERT_TRUE(r.has_value());
    const std::string& t = r->text;
    if (t.rfind("conf set ", 0) == 0) {
      ++sets;
      p.on_reply(r->motor_id, r->seq, "OK\r\n", true, now);
    } else {
      ++gets;
      // Echo the value pushed for this key by looking it up in the deployment.
      const std::string key = t.substr(9);
      const auto* m = d.find_motor(r->motor_id);
      ASSERT_NE(m, nullptr);
      double pushed = 0.0;
      bool found = false;
      for (const auto& st : m->firmware.settings()) {
        if (st.key->key == key) {
          pushed = st.value;
          found = true;
        }
      }
      ASSERT_TRUE(found) << key;
      p.on_reply(r->motor_id, r->seq, std::to_string(pushed) + "\r\n", true, now);
    }
    now += 1000;
  }
  EXPECT_TRUE(p.done());
  EXPECT_EQ(sets, expected);
  EXPECT_EQ(gets, expected);
}

TEST(RobotConfigPusher, ReadBackMismatchFailsNamingTheMotorAndKey) {
  const auto d = robot_test::load("sim_leg.yaml");
  fr::ConfigPusher p(d, {});
  auto r = p.poll(0);
  p.on_reply(r->motor_id, r->seq, "OK", true, 0);
  r = p.poll(0);
  p.on_reply(r->motor_id, r->seq, "12345", true, 0);
  EXPECT_TRUE(p.failed());
  EXPECT_EQ(p.failed_motor(), d.motors[0].id);
  EXPECT_NE(p.error().find(d.motors[0].firmware.settings().front().key->key), std::string::npos);
}

TEST(RobotConfigPusher, ControllerErrorFails) {
  const auto d = robot_test::load("sim_leg.yaml");
  fr::ConfigPusher p(d, {});
  auto r = p.poll(0);
  p.on_reply(r->motor_id, r->seq, "ERR out of range\r\n", false, 0);
  EXPECT_TRUE(p.failed());
  EXPECT_NE(p.error().find("out of range"), std::string::npos);
}

TEST(RobotConfigPusher, MissingReplyIsRetriedThenFails) {
  const auto d = robot_test::load("sim_leg.yaml");
  fr::ConfigPusher p(d, fr::ConfigPusher::Options{100, 3});
  auto first = p.poll(0);
  ASSERT_TRUE(first.has_value());
  EXPECT_FALSE(p.poll(50).has_value());  // still waiting
  auto second = p.poll(100);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->text, first->text);
  EXPECT_NE(second->seq, first->seq);
  p.on_reply(first->motor_id, first->seq, "OK", true, 150);  // late reply to the first attempt: ignored
  EXPECT_TRUE(p.poll(200).has_value());                      // third attempt
  EXPECT_FALSE(p.poll(300).has_value());
  EXPECT_TRUE(p.failed());
}

TEST(RobotConfigPusher, ReadBackComparesAtFloatPrecision) {
  EXPECT_TRUE(fr::firmware_value_matches(0.1, static_cast<double>(0.1f)));
  EXPECT_FALSE(fr::firmware_value_matches(0.1, 0.1001));
}

// ---------------------------------------------------------------------------------------------------------
namespace {

constexpr std::int64_t kCycleNs = 5'000'000;  // focrt-supervisor waits up to 5 ms between steps

// The transport and its controllers as ConfigPush sees them through its ports. Each controller holds a
// float ServoConfig and answers a request line the way the firmware's console does: `conf set KEY VALUE`
// through fw::config_set ("OK", "ERR unknown key", "ERR out of range"), `conf get KEY` with the stored
// float; a set that makes the whole configuration inconsistent (fw::derive) is refused, as the servo does.
// Replies are available at the next step.
struct FakeStack final : fr::ConfigPushPorts {
  const focrt::config::Deployment& d;
  std::map<std::uint8_t, focrt::fw::ServoConfig<float>> controllers;
  std::set<std::uint8_t> silent;              // never answer: the transport reports kTimeout
  std::map<std::uint8_t, int> timeouts_left;  // answer only after this many timeouts
  std::set<std::uint8_t> unknown;             // not on this transport: kUnknownMotor
  bool transport_replies = true;              // false: requests vanish (no transport)
  bool transport_up = true;                   // publishes MotorStates
  std::uint64_t states_seq = 0;
  std::int64_t now_ns = 0;

  std::vector<fi::DiagnosticRequest> sent;
  std::deque<fi::DiagnosticReply> replies;
  std::vector<fi::MotorCommands> commands;
  int statuses = 0;
  int drops = 0;

  // Each controller starts as focrt-fw-sim configures one for an x4114_class motor: 31 A continuous,
  // 50 A for 5 s (libs/motor presets.hpp), the firmware's defaults otherwise.
  explicit FakeStack(const focrt::config::Deployment& dep) : d(dep) {
    for (const auto& m : d.motors) {
      focrt::fw::ServoConfig<float> c;
      c.max_current_A = 31.0f;
      c.peak_current_A = 50.0f;
      c.peak_time_s = 5.0f;
      controllers[static_cast<std::uint8_t>(m.id)] = c;
    }
  }

  bool take_states(fi::MotorStates& out) override {
    if (!transport_up) return false;
    out = robot_test::states(d, ++states_seq, now_ns);
    return true;
  }
  void drop_joint_commands() override { ++drops; }
  void publish_commands(const fi::MotorCommands& c, std::int64_t) override { commands.push_back(c); }
  void publish_status(std::int64_t) override { ++statuses; }
  bool take_reply(fi::DiagnosticReply& out) override {
    if (replies.empty()) return false;
    out = replies.front();
    replies.pop_front();
    return true;
  }
  void send_request(const fi::DiagnosticRequest& r) override {
    sent.push_back(r);
    if (!transport_replies) return;
    fi::DiagnosticReply rep;
    rep.motor_id = r.motor_id;
    rep.seq = r.seq;
    if (unknown.count(r.motor_id)) {
      rep.result = fi::DiagnosticResult::kUnknownMotor;
    } else if (silent.count(r.motor_id) || timeouts_left[r.motor_id] > 0) {
      if (!silent.count(r.motor_id)) --timeouts_left[r.motor_id];
      rep.result = fi::DiagnosticResult::kTimeout;
    } else {
      answer(r, rep);
    }
    rep.ok = rep.result == fi::DiagnosticResult::kOk ? 1 : 0;
    replies.push_back(rep);
  }

  void answer(const fi::DiagnosticRequest& r, fi::DiagnosticReply& rep) {
    std::istringstream in{std::string(fi::request_text(r))};
    std::string conf, verb, key, value;
    in >> conf >> verb >> key >> value;
    auto& cfg = controllers.at(r.motor_id);
    std::string text;
    if (conf == "conf" && verb == "set") {
      // As fw::Servo::set_config_value: the field's own check, then the whole configuration's.
      auto c = cfg;
      switch (focrt::fw::config_set(c, key.c_str(), std::strtof(value.c_str(), nullptr))) {
        case focrt::fw::ConfigSetResult::kOk:
          if (focrt::fw::derive(c)) {
            cfg = c;
            text = "OK\r\n";
          } else {
            text = "ERR out of range\r\n";
          }
          break;
        case focrt::fw::ConfigSetResult::kUnknownKey:
          text = "ERR unknown key\r\n";
          break;
        case focrt::fw::ConfigSetResult::kOutOfRange:
          text = "ERR out of range\r\n";
          break;
      }
    } else if (conf == "conf" && verb == "get") {
      const auto v = focrt::fw::config_get(cfg, key.c_str());
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.9g\r\n", v ? static_cast<double>(*v) : 0.0);
      text = v ? buf : "ERR unknown key\r\n";
    } else {
      text = "ERR unknown command\r\n";
    }
    rep.result =
        text.rfind("ERR", 0) == 0 ? fi::DiagnosticResult::kControllerError : fi::DiagnosticResult::kOk;
    for (std::size_t i = 0; i < text.size(); ++i) rep.text[i] = text[i];
    rep.text_length = static_cast<std::uint32_t>(text.size());
  }
};

fr::Supervisor make_supervisor(const focrt::config::Deployment& d) {
  auto s = fr::Supervisor::create(d, 1000.0);
  EXPECT_TRUE(s.ok()) << s.error();
  return std::move(*s);
}

// Steps the push every 5 ms until it ends (or max_cycles), then finishes it. Returns the cycles run.
int run(fr::ConfigPush& push, FakeStack& io, int max_cycles = 100000) {
  int cycles = 0;
  while (cycles < max_cycles) {
    io.now_ns += kCycleNs;
    ++cycles;
    if (!push.step(io.now_ns)) break;
  }
  push.finish(io.now_ns);
  return cycles;
}

std::size_t count_sent(const FakeStack& io, const std::string& text) {
  std::size_t n = 0;
  for (const auto& r : io.sent) n += fi::request_text(r) == text ? 1 : 0;
  return n;
}

}  // namespace

TEST(RobotConfigPush, EveryKeyOfEveryMotorReachesItsControllerAndIsReadBack) {
  const auto d = robot_test::load("quadruped_socketcan.yaml");  // 12 motors, 8 keys each
  auto sup = make_supervisor(d);
  FakeStack io(d);
  fr::ConfigPush push(d, sup, io, {});
  EXPECT_EQ(sup.state(), fi::SupervisorState::kConfiguring);
  run(push, io);
  EXPECT_TRUE(push.done());
  EXPECT_EQ(sup.state(), fi::SupervisorState::kArmed);
  std::size_t keys = 0;
  for (const auto& m : d.motors) {
    const auto& cfg = io.controllers.at(static_cast<std::uint8_t>(m.id));
    for (const auto& s : m.firmware.settings()) {
      ++keys;
      const std::string key(s.key->key);
      // Once each: the set with the deployment's value, then the read-back.
      std::size_t sets = 0, gets = 0;
      for (const auto& r : io.sent) {
        if (r.motor_id != m.id) continue;
        const std::string t(fi::request_text(r));
        sets += t.rfind("conf set " + key + " ", 0) == 0 ? 1 : 0;
        gets += t == "conf get " + key ? 1 : 0;
      }
      EXPECT_EQ(sets, 1u) << "motor " << m.id << " " << key;
      EXPECT_EQ(gets, 1u) << "motor " << m.id << " " << key;
      const auto v = focrt::fw::config_get(cfg, key.c_str());
      ASSERT_TRUE(v.has_value()) << key;
      EXPECT_EQ(*v, static_cast<float>(s.value)) << "motor " << m.id << " " << key;
    }
  }
  EXPECT_EQ(keys, 96u);
  EXPECT_EQ(io.sent.size(), 2 * keys);
  EXPECT_EQ(push.keys(), keys);
  EXPECT_EQ(push.summary(), "96 firmware keys written and read back");
  for (const auto& r : io.sent) EXPECT_DOUBLE_EQ(r.timeout_s, 0.25);
}

TEST(RobotConfigPush, StopCommandsAnswerEveryStatesSampleWhileConfiguring) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  fr::ConfigPush push(d, sup, io, {});
  const int cycles = run(push, io);
  ASSERT_TRUE(push.done());
  EXPECT_EQ(io.statuses, cycles);
  EXPECT_EQ(io.drops, cycles);
  ASSERT_EQ(io.commands.size(), static_cast<std::size_t>(cycles));
  for (const auto& c : io.commands) {
    ASSERT_EQ(c.motor_count, d.motors.size());
    for (std::size_t i = 0; i < d.motors.size(); ++i) {
      EXPECT_EQ(c.motors[i].id, d.motors[i].id);
      EXPECT_EQ(c.motors[i].mode, fi::MotorMode::kStopped);
    }
  }
}

TEST(RobotConfigPush, NothingIsSentBeforeTheTransportIsUp) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  io.transport_up = false;
  fr::ConfigPush push(d, sup, io, {});
  for (int i = 0; i < 400; ++i) {  // 2 s
    io.now_ns += kCycleNs;
    EXPECT_TRUE(push.step(io.now_ns));
  }
  EXPECT_TRUE(io.sent.empty());
  EXPECT_TRUE(io.commands.empty());
  io.transport_up = true;
  run(push, io);
  EXPECT_TRUE(push.done());
  EXPECT_EQ(sup.state(), fi::SupervisorState::kArmed);
}

TEST(RobotConfigPush, ARefusedKeyFailsNamingTheMotorTheLineAndTheAnswer) {
  auto d = robot_test::load("sim_leg.yaml");
  // In the key's range, but above the controller's peak current (50 A): the firmware refuses the
  // resulting configuration.
  d.motors[1].firmware = {};
  d.motors[1].firmware.set(focrt::config::firmware_key_index("servo.default_timeout_s"), 0.2);
  d.motors[1].firmware.set(focrt::config::firmware_key_index("servo.max_current_A"), 60.0);
  d.motors[1].firmware.set(focrt::config::firmware_key_index("servo.fault_temperature"), 70.0);
  auto sup = make_supervisor(d);
  FakeStack io(d);
  fr::ConfigPush push(d, sup, io, {});
  run(push, io);
  EXPECT_TRUE(push.failed());
  EXPECT_EQ(push.summary(),
            "configuration failed: motor 2: 'conf set servo.max_current_A 60' refused: ERR out of range");
  EXPECT_EQ(sup.state(), fi::SupervisorState::kFault);
  EXPECT_EQ(sup.fault_reason(), fi::FaultReason::kConfigFailed);
  EXPECT_EQ(sup.faulted_motor_id(), 2);
  // Motor 1 fully configured, motor 2's first key too; nothing after the refused line.
  EXPECT_EQ(std::string(fi::request_text(io.sent.back())), "conf set servo.max_current_A 60");
  EXPECT_EQ(count_sent(io, "conf set servo.max_current_A 60"), 1u);
  EXPECT_EQ(count_sent(io, "conf get servo.default_timeout_s"), 2u);  // both motors
  EXPECT_EQ(count_sent(io, "conf set servo.fault_temperature 70"), 0u);
  EXPECT_FLOAT_EQ(io.controllers.at(2).max_current_A, 31.0f);  // unchanged
}

TEST(RobotConfigPush, AControllerThatDoesNotAnswerIsNamedAfterTheRetries) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  io.silent.insert(2);
  fr::ConfigPush push(d, sup, io, {});
  const int cycles = run(push, io);
  ASSERT_TRUE(push.failed());
  const std::string first = "conf set servo.max_current_A 25";  // sim_leg.yaml's first key of motor 2
  EXPECT_EQ(push.summary(),
            "configuration failed: motor 2 does not answer: the transport timed out waiting for "
            "its answer to '" +
                first + "' on all 3 attempts");
  EXPECT_EQ(count_sent(io, first), 4u);  // motor 1 once, motor 2 retried as before: 3 attempts, 0.5 s apart
  std::vector<std::int64_t> at;
  for (const auto& r : io.sent) {
    if (r.motor_id == 2) at.push_back(r.publish_time_ns);
  }
  ASSERT_EQ(at.size(), 3u);
  EXPECT_GE(at[1] - at[0], 500'000'000);
  EXPECT_LT(at[1] - at[0], 500'000'000 + 2 * kCycleNs);
  EXPECT_GE(at[2] - at[1], 500'000'000);
  EXPECT_LT(cycles * kCycleNs, at[2] + 500'000'000 + 2 * kCycleNs);  // gave up one reply timeout later
  EXPECT_EQ(sup.state(), fi::SupervisorState::kFault);
  EXPECT_EQ(sup.faulted_motor_id(), 2);
}

TEST(RobotConfigPush, ATransportTimeoutIsRetriedAndThePushGoesOn) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  io.timeouts_left[1] = 2;  // the first two exchanges with motor 1 are lost, the third is answered
  fr::ConfigPush push(d, sup, io, {});
  run(push, io);
  EXPECT_TRUE(push.done()) << push.summary();
  EXPECT_EQ(sup.state(), fi::SupervisorState::kArmed);
  EXPECT_EQ(io.sent.size(), 2 * push.keys() + 2);
}

TEST(RobotConfigPush, NoReplyFromTheTransportIsNamed) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  io.transport_replies = false;
  fr::ConfigPush push(d, sup, io, {});
  run(push, io);
  ASSERT_TRUE(push.failed());
  EXPECT_EQ(push.summary(),
            "configuration failed: motor 1: no reply from the transport to 'conf set servo.max_current_A 25' "
            "after 3 attempts (is focrt-can-transport running for this robot?)");
  EXPECT_EQ(io.sent.size(), 3u);
}

TEST(RobotConfigPush, AMotorTheTransportDoesNotHaveIsNamed) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  io.unknown.insert(1);
  fr::ConfigPush push(d, sup, io, {});
  run(push, io);
  EXPECT_EQ(
      push.summary(),
      "configuration failed: motor 1: 'conf set servo.max_current_A 25' failed: the transport has no motor 1 "
      "in its deployment");
  EXPECT_EQ(io.sent.size(), 1u);
}

TEST(RobotConfigPush, AReadBackThatDiffersFailsNamingTheKey) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  // Motor 2's firmware keeps its old value (acknowledges the set, stores nothing).
  struct Forgetful final : fr::ConfigPushPorts {
    FakeStack& inner;
    explicit Forgetful(FakeStack& s) : inner(s) {}
    bool take_states(fi::MotorStates& o) override { return inner.take_states(o); }
    void drop_joint_commands() override {}
    void publish_commands(const fi::MotorCommands& c, std::int64_t t) override {
      inner.publish_commands(c, t);
    }
    void publish_status(std::int64_t t) override { inner.publish_status(t); }
    bool take_reply(fi::DiagnosticReply& o) override { return inner.take_reply(o); }
    void send_request(const fi::DiagnosticRequest& r) override {
      const auto before = inner.controllers.at(2);
      inner.send_request(r);
      if (r.motor_id == 2) inner.controllers.at(2) = before;
    }
  } forgetful(io);
  fr::ConfigPush push(d, sup, forgetful, {});
  run(push, io);
  EXPECT_EQ(push.summary(), "configuration failed: motor 2: servo.max_current_A reads back '31', pushed 25");
  EXPECT_EQ(sup.faulted_motor_id(), 2);
}

TEST(RobotConfigPush, APushCutShortFailsSafe) {
  const auto d = robot_test::load("sim_leg.yaml");
  auto sup = make_supervisor(d);
  FakeStack io(d);
  fr::ConfigPush push(d, sup, io, {});
  for (int i = 0; i < 5; ++i) {
    io.now_ns += kCycleNs;
    ASSERT_TRUE(push.step(io.now_ns));
  }
  push.finish(io.now_ns);  // a stop request ended the loop
  EXPECT_EQ(push.summary(), "configuration interrupted after 2 of 6 firmware keys");
  EXPECT_EQ(sup.state(), fi::SupervisorState::kFault);
  EXPECT_EQ(sup.fault_reason(), fi::FaultReason::kConfigFailed);
  EXPECT_FALSE(push.step(io.now_ns + kCycleNs));
  EXPECT_EQ(sup.state(), fi::SupervisorState::kFault);
}
