// Firmware register server end to end in one process: a host client (libs/protocol builders and reply
// parser) drives one simulated controller (SIL firmware + CAN node) over a libs/can SimBus. Time is
// simulated; expectations come from the plant's truth, the configured gains and the motor constants.
#include <gtest/gtest.h>

#include <cmath>

#include "bus_rig.hpp"

using namespace fwcan_it;

namespace {
constexpr double kCycle_s = 0.001;  // the host's command rate
}

TEST(FwCanEndToEnd, PositionModeReachesTheCommandedPosition) {
  BusRig rig;
  protocol::PositionCommand<double> c;
  c.position_rev = 0.25;
  c.velocity_rev_s = 0.0;
  protocol::ServoState<double> s;
  for (int i = 0; i < 600; ++i) {
    s = rig.command_and_query(position_frame(c));
    rig.controller().advance(kCycle_s);
  }
  s = rig.query();
  ASSERT_TRUE(s.mode);
  EXPECT_EQ(*s.mode, 10);
  EXPECT_NEAR(s.position_rev, 0.25, 0.005);
  // What the servo reports over the bus is what the plant does.
  EXPECT_NEAR(s.position_rev, rig.controller().sil().true_position_rev(), 2e-3);
  EXPECT_NEAR(s.velocity_rev_s, 0.0, 0.05);
}

TEST(FwCanEndToEnd, ImpedanceStiffnessIsKpTimesKpScale) {
  BusRig rig;
  const double kp_Nm_rev = rig.controller().sil().servo().config().pid_position_kp_Nm_rev;
  const double kp_scale = 0.5;
  const double load_Nm = 0.2;
  rig.controller().sil().set_load_torque_Nm(static_cast<float>(load_Nm));
  protocol::PositionCommand<double> c;
  c.position_rev = 0.0;
  c.velocity_rev_s = 0.0;
  c.kp_scale = kp_scale;
  c.kd_scale = 1.0;
  for (int i = 0; i < 1500; ++i) {
    (void)rig.command_and_query(position_frame(c));
    rig.controller().advance(kCycle_s);
  }
  const auto s = rig.query();
  // Static balance: kp·kp_scale·(0 − x) = τ_load  →  x = −τ_load / (kp·kp_scale).
  const double expected = -load_Nm / (kp_Nm_rev * kp_scale);
  EXPECT_NEAR(s.position_rev, expected, 0.05 * std::fabs(expected));
}

TEST(FwCanEndToEnd, MaximumTorqueLimitsTheHoldingTorque) {
  BusRig rig;
  rig.controller().sil().set_load_torque_Nm(0.3f);
  protocol::PositionCommand<double> c;
  c.position_rev = 0.0;
  c.velocity_rev_s = 0.0;
  c.maximum_torque_Nm = 0.1;
  protocol::ServoState<double> s;
  // 20 ms: long enough to see the load win, short enough that the back-driven rotor stays slow.
  for (int i = 0; i < 20; ++i) {
    s = rig.command_and_query(position_frame(c));
    rig.controller().advance(kCycle_s);
    if (std::isfinite(s.torque_Nm)) {
      EXPECT_LE(std::fabs(s.torque_Nm), 0.1 * 1.1 + 0.01);
    }
  }
  ASSERT_TRUE(s.mode);
  EXPECT_EQ(*s.mode, 10);
  EXPECT_LT(s.velocity_rev_s, -0.5);    // the load wins: the motor is back-driven
  EXPECT_NEAR(s.torque_Nm, 0.1, 0.02);  // holding with all it is allowed
}

TEST(FwCanEndToEnd, CurrentModeTracksTheCommandedCurrent) {
  BusRig rig;
  const auto& cfg = rig.controller().sil().servo().config();
  const double kt = kt_from_kv(cfg.motor_kv_rpm_V);
  const double iq = 2.0;
  // Hold the rotor near standstill with an opposing load equal to the expected torque.
  rig.controller().sil().set_load_torque_Nm(static_cast<float>(kt * iq));
  protocol::ServoState<double> s;
  for (int i = 0; i < 50; ++i) {
    s = rig.command_and_query(current_frame(iq));
    rig.controller().advance(kCycle_s);
  }
  ASSERT_TRUE(s.mode);
  EXPECT_EQ(*s.mode, 9);
  EXPECT_NEAR(s.q_current_A, iq, 0.05 * iq);
  EXPECT_NEAR(s.d_current_A, 0.0, 0.1);
  EXPECT_NEAR(s.torque_Nm, kt * iq, 0.05 * kt * iq);
  EXPECT_NEAR(s.velocity_rev_s, 0.0, 0.5);
}

TEST(FwCanEndToEnd, StopFreewheelsAndReportsModeZero) {
  BusRig rig;
  for (int i = 0; i < 20; ++i) {
    (void)rig.command_and_query(current_frame(1.0));
    rig.controller().advance(kCycle_s);
  }
  (void)rig.command_and_query(stop_frame());
  rig.controller().advance(0.005);
  const auto s = rig.query();
  EXPECT_EQ(*s.mode, 0);
  EXPECT_NEAR(s.q_current_A, 0.0, 0.2);
}

TEST(FwCanEndToEnd, WatchdogExpiryEntersPositionTimeoutInSimulatedTime) {
  BusRig rig;
  const double timeout_s = rig.controller().sil().servo().config().default_timeout_s;
  ASSERT_NEAR(timeout_s, 0.1, 1e-6);
  protocol::PositionCommand<double> c;
  c.position_rev = 0.0;
  for (int i = 0; i < 100; ++i) {
    (void)rig.command_and_query(position_frame(c));
    rig.controller().advance(kCycle_s);
  }
  // The client goes silent except for queries (which are not commands and do not feed the watchdog).
  const double last_command_s = rig.controller().time_s() - kCycle_s;
  rig.controller().advance(timeout_s - 0.01 - kCycle_s);
  EXPECT_EQ(*rig.query().mode, 10) << "still inside the timeout at t = "
                                   << rig.controller().time_s() - last_command_s;
  rig.controller().advance(0.02);
  EXPECT_EQ(*rig.query().mode, 11) << "timed out at t = " << rig.controller().time_s() - last_command_s;
  // Mode 11 is latched: a position command does not leave it, a stop does.
  (void)rig.command_and_query(position_frame(c));
  rig.controller().advance(kCycle_s);
  EXPECT_EQ(*rig.query().mode, 11);
  (void)rig.command_and_query(stop_frame());
  rig.controller().advance(kCycle_s);
  EXPECT_EQ(*rig.query().mode, 0);
}

TEST(FwCanEndToEnd, PerCommandWatchdogTimeoutOverridesTheDefault) {
  BusRig rig;
  protocol::PositionCommand<double> c;
  c.position_rev = 0.0;
  c.watchdog_timeout_s = 0.03;
  (void)rig.command_and_query(position_frame(c));
  rig.controller().advance(0.02);
  EXPECT_EQ(*rig.query().mode, 10);
  rig.controller().advance(0.02);
  EXPECT_EQ(*rig.query().mode, 11);
}

TEST(FwCanEndToEnd, ConfSetPidDqKpChangesTheRunningCurrentLoopGain) {
  BusRig rig;
  const double iq = 2.0;
  auto first_period_vq = [&](double kp) {
    EXPECT_EQ(rig.console("conf set servo.pid_dq.ki 0"), "OK\r\n");
    EXPECT_EQ(rig.console("conf set servo.pid_dq.kp " + std::to_string(kp)), "OK\r\n");
    EXPECT_EQ(std::stof(rig.console("conf get servo.pid_dq.kp")), static_cast<float>(kp));
    rig.controller().advance(0.002);  // the derived gains reach the ISR at its next period boundary
    (void)rig.exchange(current_frame(iq), false);
    rig.controller().advance(1.0 / 40000.0);  // exactly one ISR period with the new command
    protocol::FrameWriter w;
    EXPECT_TRUE(w.add_read(protocol::ValueType::kFloat, protocol::reg::kQVoltage, 1));
    const auto reply = rig.exchange(w);
    protocol::ParsedFrame p;
    EXPECT_TRUE(reply && p.parse(reply->payload()).ok());
    const double vq = protocol::find_reply_value<double>(p, protocol::reg::kQVoltage).value_or(NAN);
    (void)rig.command_and_query(stop_frame());
    rig.controller().advance(0.02);  // current decays, rotor nearly at rest again
    return vq;
  };
  // A P-only current loop at standstill answers a step of e = iq with v_q = kp·e in its first period.
  const double v1 = first_period_vq(0.05);
  const double v2 = first_period_vq(0.2);
  EXPECT_NEAR(v1, 0.05 * iq, 0.1 * 0.05 * iq);
  EXPECT_NEAR(v2, 0.2 * iq, 0.1 * 0.2 * iq);
}

TEST(FwCanEndToEnd, QueryReportsBusVoltageAndNoFault) {
  BusRig rig;
  rig.controller().advance(0.002);
  const auto s = rig.query();
  EXPECT_NEAR(s.voltage_V, 24.0, 0.5);
  ASSERT_TRUE(s.fault);
  EXPECT_EQ(*s.fault, 0);
}
