// The firmware configuration push: set then read back each key, in order; errors and mismatches fail
// naming the motor; a missing reply is retried, then fails.
#include <gtest/gtest.h>

#include "focrt/robot/supervisor.hpp"
#include "test_util.hpp"

namespace fr = focrt::robot;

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
