// The diagnostic console over the CAN tunnel: moteus-style conf commands against the firmware config.
#include <gtest/gtest.h>

#include <sstream>

#include "fw_can_test_util.hpp"

using namespace fwcan_test;

TEST(FwCanConsole, ConfGetAnswersTheConfiguredValue) {
  Controller c(x4114_config());
  const float kp = c.sil().servo().config().pid_position_kp_Nm_rev;
  const std::string out = console(c, "conf get servo.pid_position.kp");
  EXPECT_EQ(std::stof(out), kp);
  EXPECT_EQ(out.substr(out.size() - 2), "\r\n");
}

TEST(FwCanConsole, ConfSetChangesTheServoConfiguration) {
  Controller c(x4114_config());
  EXPECT_EQ(console(c, "conf set servo.pid_position.kd 0.35"), "OK\r\n");
  EXPECT_FLOAT_EQ(c.sil().servo().config().pid_position_kd_Nm_s_rev, 0.35f);
  EXPECT_EQ(console(c, "conf get servo.pid_position.kd"), "0.35\r\n");
}

TEST(FwCanConsole, ConfSetRefusesUnknownKeysOutOfRangeAndBadValues) {
  Controller c(x4114_config());
  EXPECT_EQ(console(c, "conf set servo.no_such_key 1"), "ERR unknown key\r\n");
  EXPECT_EQ(console(c, "conf set servo.pwm_rate_hz 1000"), "ERR out of range\r\n");
  EXPECT_EQ(console(c, "conf set servo.max_current_A 1.5amps"), "ERR bad value\r\n");
  EXPECT_EQ(console(c, "conf get nope"), "ERR unknown key\r\n");
  EXPECT_EQ(console(c, "hello"), "ERR unknown command\r\n");
}

// moteus_tool opens every session with "tel stop" and then drains the stream: the answer must be a plain OK
// (focrt streams no console telemetry), while the telemetry commands focrt lacks stay unknown.
TEST(FwCanConsole, TelStopIsAcknowledgedAndOtherTelCommandsAreUnknown) {
  Controller c(x4114_config());
  EXPECT_EQ(console(c, "tel stop"), "OK\r\n");
  EXPECT_EQ(console(c, "tel get servo_stats"), "ERR unknown command\r\n");
  EXPECT_EQ(console(c, "tel stop now"), "ERR unknown command\r\n");
  EXPECT_EQ(console(c, "conf get servo.pwm_rate_hz"), "40000\r\n");
}

// moteus_tool --stop sends "d stop": a servo holding position must end up stopped (gates off).
TEST(FwCanConsole, DStopStopsAServoThatIsRunning) {
  Controller c(x4114_config());
  focrt::fw::ServoCommand<float> hold;
  hold.mode = focrt::fw::Mode::kPosition;
  hold.position_rev = 0.0f;
  c.sil().servo().command(hold);
  c.advance(0.01);
  ASSERT_EQ(c.status().mode, focrt::fw::Mode::kPosition);
  EXPECT_EQ(console(c, "d stop"), "OK\r\n");
  c.advance(0.01);
  EXPECT_EQ(c.status().mode, focrt::fw::Mode::kStopped);
  EXPECT_EQ(console(c, "d stop now"), "ERR unknown command\r\n");
}

TEST(FwCanConsole, ConfSetRefusesAnInconsistentConfiguration) {
  Controller c(x4114_config());
  const float peak = c.sil().servo().config().peak_current_A;
  // In range on its own, but above the peak current, which derive() refuses.
  EXPECT_EQ(console(c, "conf set servo.max_current_A " + std::to_string(peak + 1.0f)),
            "ERR out of range\r\n");
  EXPECT_EQ(c.sil().servo().config().peak_current_A, peak);
}

TEST(FwCanConsole, ConfEnumerateListsEveryFieldThenOk) {
  Controller c(x4114_config());
  const std::string out = console(c, "conf enumerate", "OK\r\n");
  std::size_t fields = 0;
  focrt::fw::config_enumerate(c.sil().servo().config(), [&](const focrt::fw::FieldInfo& f, float v) {
    ++fields;
    const std::string key = std::string(f.key) + " ";
    const auto at = out.find(key);
    ASSERT_NE(at, std::string::npos) << f.key;
    const std::string value = out.substr(at + key.size(), out.find("\r\n", at) - at - key.size());
    if (std::isnan(v)) {
      EXPECT_EQ(value, "nan");
    } else {
      EXPECT_EQ(std::stof(value), v) << f.key;
    }
  });
  std::size_t lines = 0;
  for (std::size_t p = out.find("\r\n"); p != std::string::npos; p = out.find("\r\n", p + 2)) ++lines;
  EXPECT_EQ(lines, fields + 1);
  EXPECT_EQ(out.substr(out.size() - 4), "OK\r\n");
}

TEST(FwCanConsole, ConfWritePersistsAcrossABoot) {
  auto cfg = x4114_config();
  std::vector<std::uint8_t> flash;
  {
    Controller c(cfg);
    EXPECT_EQ(c.boot_load(), focrt::fw::can::FlashLoad::kEmpty);
    ASSERT_EQ(console(c, "conf set servo.pid_position.kp 7.5"), "OK\r\n");
    ASSERT_EQ(console(c, "conf write"), "OK\r\n");
    flash.assign(c.flash_bytes().begin(), c.flash_bytes().end());
  }
  cfg.flash_image = std::span<const std::uint8_t>(flash);
  Controller rebooted(cfg);
  EXPECT_EQ(rebooted.boot_load(), focrt::fw::can::FlashLoad::kOk);
  EXPECT_EQ(rebooted.sil().servo().config().pid_position_kp_Nm_rev, 7.5f);
}

TEST(FwCanConsole, ACorruptFlashBootsWithTheDefaults) {
  auto cfg = x4114_config();
  std::vector<std::uint8_t> flash;
  {
    Controller c(cfg);
    ASSERT_EQ(console(c, "conf set servo.pid_position.kp 7.5"), "OK\r\n");
    ASSERT_EQ(console(c, "conf write"), "OK\r\n");
    flash.assign(c.flash_bytes().begin(), c.flash_bytes().end());
  }
  flash[20] ^= 0x01;
  cfg.flash_image = std::span<const std::uint8_t>(flash);
  Controller rebooted(cfg);
  EXPECT_EQ(rebooted.boot_load(), focrt::fw::can::FlashLoad::kBadChecksum);
  EXPECT_EQ(rebooted.sil().servo().config().pid_position_kp_Nm_rev, cfg.defaults.pid_position_kp_Nm_rev);
}

TEST(FwCanConsole, ConfLoadAndDefaultRestoreConfigurations) {
  Controller c(x4114_config());
  const float original = c.sil().servo().config().pid_position_kp_Nm_rev;
  EXPECT_EQ(console(c, "conf load"), "ERR flash empty\r\n");
  ASSERT_EQ(console(c, "conf set servo.pid_position.kp 3"), "OK\r\n");
  ASSERT_EQ(console(c, "conf write"), "OK\r\n");
  ASSERT_EQ(console(c, "conf set servo.pid_position.kp 4"), "OK\r\n");
  EXPECT_EQ(console(c, "conf load"), "OK\r\n");
  EXPECT_EQ(c.sil().servo().config().pid_position_kp_Nm_rev, 3.0f);
  EXPECT_EQ(console(c, "conf default"), "OK\r\n");
  EXPECT_EQ(c.sil().servo().config().pid_position_kp_Nm_rev, original);
}

TEST(FwCanConsole, ALineSplitAcrossFramesIsExecutedOnce) {
  Controller c(x4114_config());
  // 61 bytes fit one tunnel frame: this command needs two.
  const std::string line = "conf set servo.pid_position.kp 00000000000000000000000000000000000000006";
  ASSERT_GT(line.size(), 61u);
  EXPECT_EQ(console(c, line), "OK\r\n");
  EXPECT_EQ(c.sil().servo().config().pid_position_kp_Nm_rev, 6.0f);
}

TEST(FwCanConsole, TunnelWithoutTheReplyBitStillExecutes) {
  Controller c(x4114_config());
  const std::string text = "conf set servo.pid_position.kp 2\n";
  protocol::FrameWriter w;
  ASSERT_EQ(protocol::add_diagnostic_write(w, protocol::kDiagnosticChannel,
                                           protocol::text_bytes(text.data(), text.size())),
            text.size());
  EXPECT_FALSE(send(c, 0x0001, w));
  EXPECT_EQ(c.sil().servo().config().pid_position_kp_Nm_rev, 2.0f);
  EXPECT_EQ(console(c, "", "OK\r\n"), "OK\r\n");  // the answer waits for the next poll
}

TEST(FwCanConsole, CurrentLimitChangeTightensTheCommandLimits) {
  Controller c(x4114_config());
  ASSERT_EQ(console(c, "conf set servo.peak_current_A 40"), "OK\r\n");
  protocol::FrameWriter w;
  ASSERT_TRUE(protocol::add_current(w, protocol::CurrentCommand<double>{100.0, 0.0}));
  ASSERT_FALSE(send(c, 0x0001, w));
  EXPECT_EQ(c.node().registers().command().i_q_A, 40.0f);
}
