// The supervisor's vetting and state machine against the deployment's limits and the contract's reaction
// times, and its thermal model against the exact first-order response.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "focrt/robot/supervisor.hpp"
#include "test_util.hpp"

namespace fr = focrt::robot;
namespace fi = focrt::interfaces;
using namespace robot_test;  // load, states, kMs

namespace {

fi::JointCommands torque_cmds(const focrt::config::Deployment& d, std::uint64_t seq, std::uint64_t source_seq,
                              std::initializer_list<double> tau) {
  fi::JointCommands c;
  c.joint_count = static_cast<std::uint32_t>(d.motors.size());
  c.seq = seq;
  c.source_seq = source_seq;
  for (std::size_t i = 0; i < d.motors.size(); ++i) {
    c.joints[i].motor_id = static_cast<std::uint8_t>(d.motors[i].id);
    c.joints[i].mode = fi::JointCommandMode::kTorque;
    c.joints[i].feedforward_torque_Nm = i < tau.size() ? *(tau.begin() + i) : 0.0;
  }
  return c;
}

// A supervisor of sim_leg.yaml (no firmware keys to push) driven to running at cycle 1.
struct Running {
  focrt::config::Deployment d;
  fr::Supervisor sup;
  fi::MotorCommands out{};
  std::uint64_t seq = 1;
  std::uint64_t cmd_seq = 1;

  static fr::Supervisor make(const focrt::config::Deployment& dep) {
    auto s = fr::Supervisor::create(dep, 1000.0);
    EXPECT_TRUE(s.ok()) << s.error();
    return std::move(*s);
  }
  explicit Running(focrt::config::Deployment dep) : d(strip(std::move(dep))), sup(make(d)) {
    EXPECT_TRUE(sup.on_motor_states(states(d, seq, 0), 0, out));  // armed: stop
    EXPECT_TRUE(sup.on_joint_commands(torque_cmds(d, cmd_seq, seq, {0.1, 0.1}), 0, out));
    EXPECT_EQ(sup.state(), fi::SupervisorState::kRunning);
  }
  static focrt::config::Deployment strip(focrt::config::Deployment dep) {
    for (auto& m : dep.motors) m.firmware = {};
    return dep;
  }
  // One healthy cycle: states then the controller's answer.
  void cycle(std::initializer_list<double> tau = {0.1, 0.1}, double q_current_A = 0.0) {
    ++seq;
    auto s = states(d, seq, static_cast<std::int64_t>(seq) * kMs);
    s.motors[0].q_current_A = q_current_A;
    sup.on_motor_states(s, static_cast<std::int64_t>(seq) * kMs, out);
    sup.on_joint_commands(torque_cmds(d, ++cmd_seq, seq, tau), static_cast<std::int64_t>(seq) * kMs, out);
  }
};

}  // namespace

TEST(RobotSupervisor, StopsEveryMotorUntilTheControllerAnswers) {
  Running r(load("sim_leg.yaml"));
  fr::Supervisor sup = Running::make(r.d);
  fi::MotorCommands out;
  ASSERT_TRUE(sup.on_motor_states(states(r.d, 1, 0), 0, out));
  EXPECT_EQ(sup.state(), fi::SupervisorState::kArmed);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(out.motors[i].mode, fi::MotorMode::kStopped);
    EXPECT_EQ(out.motors[i].id, r.d.motors[i].id);
  }
  EXPECT_EQ(out.source_seq, 1u);
}

TEST(RobotSupervisor, DeploymentWithFirmwareKeysWaitsForConfigurationBeforeArming) {
  const auto d = load("sim_leg.yaml");
  auto s = fr::Supervisor::create(d, 1000.0);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->needs_configuration());
  s->begin_configuring();
  fi::MotorCommands out;
  EXPECT_TRUE(s->on_motor_states(states(d, 1, 0), 0, out));
  EXPECT_FALSE(s->on_joint_commands(torque_cmds(d, 1, 1, {0.1, 0.1}), 0, out));
  EXPECT_EQ(s->state(), fi::SupervisorState::kConfiguring);
  s->configuration_finished(true, 0, 0);
  EXPECT_EQ(s->state(), fi::SupervisorState::kArmed);
}

// The torque constant behind the current limit is the firmware's: from motor.Kv as the deployment sets
// it, the firmware's default KV (fw/config.hpp: 340 rpm/V) otherwise, never the simulator's motor class.
TEST(RobotSupervisor, TorqueConstantFollowsTheFirmwareKvNotTheSimPreset) {
  auto d = load("sim_leg.yaml");
  d.motors[0].sim_preset = "gimbal_4822_class";  // a 90 rpm/V motor class: must not enter
  d.motors[0].firmware = {};
  d.motors[1].firmware = {};
  d.motors[1].firmware.set(focrt::config::firmware_key_index("motor.Kv"), 100.0);
  const auto s = fr::Supervisor::create(d, 1000.0);
  ASSERT_TRUE(s.ok()) << s.error();
  // conventions.md: Kt_q = (√3/2)·60/(2π·KV) with KV the line-line peak back-EMF constant.
  const auto kt = [](double kv) { return std::sqrt(3.0) / 2.0 * 60.0 / (2.0 * std::numbers::pi * kv); };
  EXPECT_NEAR(s->limits(0).kt_Nm_A, kt(340.0), 1e-12);
  EXPECT_NEAR(s->limits(1).kt_Nm_A, kt(100.0), 1e-12);
}

TEST(RobotSupervisor, FailedConfigurationLatchesSafeNamingTheMotor) {
  const auto d = load("sim_leg.yaml");
  auto s = fr::Supervisor::create(d, 1000.0);
  ASSERT_TRUE(s.ok());
  s->begin_configuring();
  s->configuration_finished(false, 2, 5);
  fi::MotorCommands out;
  EXPECT_TRUE(s->on_motor_states(states(d, 1, 0), 0, out));
  EXPECT_EQ(s->state(), fi::SupervisorState::kSafe);
  EXPECT_EQ(s->fault_reason(), fi::FaultReason::kConfigFailed);
  EXPECT_EQ(s->faulted_motor_id(), 2);
}

TEST(RobotSupervisor, TorqueIsClampedToTheDeploymentLimitAndFlagged) {
  auto d = load("sim_leg.yaml");
  d.motors[0].current_limit_A = 100.0;  // so that torque_limit_Nm, not the current, is the binding limit
  Running r(d);
  r.cycle({5.0, -0.2});
  EXPECT_DOUBLE_EQ(r.out.motors[0].feedforward_torque_Nm, 1.5);  // torque_limit_Nm
  EXPECT_EQ(r.out.motors[0].limited, 1);
  EXPECT_DOUBLE_EQ(r.out.motors[1].feedforward_torque_Nm, -0.2);
  EXPECT_EQ(r.out.motors[1].limited, 0);
  EXPECT_EQ(r.out.motors[0].kp_scale, 0.0);
  EXPECT_EQ(r.out.motors[0].kd_scale, 0.0);
  EXPECT_DOUBLE_EQ(r.out.motors[0].watchdog_timeout_s, r.d.supervisor.command_timeout_s);
  fi::SupervisorStatus st;
  r.sup.fill_status(st, 0);
  EXPECT_NE(st.motors[0].flags & fi::kFlagTorqueLimited, 0);
}

TEST(RobotSupervisor, CurrentLimitCapsTorqueThroughTheTorqueConstant) {
  auto d = load("sim_leg.yaml");
  d.motors[0].current_limit_A = 2.0;
  Running r(d);
  // x4114 class, KV 340 rpm/V: Kt_q = (√3/2)·60/(2π·340).
  const double kt = std::sqrt(3.0) / 2.0 * 60.0 / (2 * std::numbers::pi * 340.0);
  r.cycle({1.4, 0.0});
  EXPECT_NEAR(r.out.motors[0].feedforward_torque_Nm, 2.0 * kt, 1e-6);
}

TEST(RobotSupervisor, CommandsStayInJointUnitsAndTheGearMultipliesTheCurrentLimit) {
  auto d = load("sim_leg.yaml");
  d.motors[1].direction = -1;
  d.motors[1].gear_ratio = 4.0;
  d.motors[1].torque_limit_Nm = 6.0;
  d.motors[1].current_limit_A = 10.0;
  Running r(d);
  r.cycle({0.0, 0.5});
  EXPECT_NEAR(r.out.motors[1].feedforward_torque_Nm, 0.5, 1e-12);  // joint units in, joint units out
  // 10 A through Kt_q of the x4114 class and a 4:1 gear at the joint.
  const double kt = std::sqrt(3.0) / 2.0 * 60.0 / (2 * std::numbers::pi * 340.0);
  r.cycle({0.0, 5.0});
  EXPECT_NEAR(r.out.motors[1].feedforward_torque_Nm, 10.0 * kt * 4.0, 1e-6);
}

TEST(RobotSupervisor, PositionCommandsAreClampedIntoTheJointRangeAndGainsIntoUnity) {
  Running r(load("sim_leg.yaml"));
  fi::JointCommands c = torque_cmds(r.d, 100, r.seq, {0.0, 0.0});
  c.joints[0].mode = fi::JointCommandMode::kPosition;
  c.joints[0].position_rad = 9.0;
  c.joints[0].velocity_rad_s = -100.0;
  c.joints[0].kp_scale = 3.0;
  c.joints[0].kd_scale = 0.5;
  ASSERT_TRUE(r.sup.on_joint_commands(c, 0, r.out));
  EXPECT_DOUBLE_EQ(r.out.motors[0].position_rad, 2.5);
  EXPECT_DOUBLE_EQ(r.out.motors[0].velocity_rad_s, -30.0);
  EXPECT_DOUBLE_EQ(r.out.motors[0].kp_scale, 1.0);
  EXPECT_DOUBLE_EQ(r.out.motors[0].kd_scale, 0.5);
  EXPECT_EQ(r.out.motors[0].limited, 1);
}

TEST(RobotSupervisor, NonFiniteRequestStopsThatMotor) {
  Running r(load("sim_leg.yaml"));
  r.cycle({std::nan(""), 0.1});
  EXPECT_EQ(r.out.motors[0].mode, fi::MotorMode::kStopped);
  EXPECT_EQ(r.out.motors[1].mode, fi::MotorMode::kPosition);
}

TEST(RobotSupervisor, HeartbeatLossTriggersTheSafeActionAfterTheTimeoutInCycles) {
  auto d = load("sim_leg.yaml");  // heartbeat_timeout_s 0.01 at 1 kHz: 10 cycles; safe action damp
  Running r(d);
  ASSERT_EQ(r.sup.heartbeat_timeout_cycles(), 10u);
  const std::uint64_t last_answered = r.seq;
  std::uint64_t reacted_at = 0;
  for (int k = 0; k < 30 && reacted_at == 0; ++k) {
    ++r.seq;
    const std::int64_t t = static_cast<std::int64_t>(last_answered) * kMs;  // clock frozen: count only cycles
    if (r.sup.on_motor_states(states(d, r.seq, t), t, r.out)) reacted_at = r.seq;
  }
  EXPECT_EQ(reacted_at - last_answered, 11u);  // age 11 > 10 cycles
  EXPECT_LE((reacted_at - last_answered), 20u);
  EXPECT_EQ(r.sup.fault_reason(), fi::FaultReason::kHeartbeatTimeout);
  EXPECT_EQ(r.out.motors[0].mode, fi::MotorMode::kPosition);
  EXPECT_EQ(r.out.motors[0].kp_scale, 0.0);
  EXPECT_DOUBLE_EQ(r.out.motors[0].kd_scale, d.supervisor.damping_kd_scale);
  EXPECT_EQ(r.out.motors[0].feedforward_torque_Nm, 0.0);
}

TEST(RobotSupervisor, StopSafeActionFreewheels) {
  auto d = load("sim_leg.yaml");
  d.supervisor.safe_action = fi::SafeAction::kStop;
  Running r(d);
  fi::ControllerHeartbeat hb;
  hb.healthy = 0;
  hb.source_seq = r.seq;
  r.sup.on_heartbeat(hb, 0);
  ++r.seq;
  ASSERT_TRUE(r.sup.on_motor_states(states(d, r.seq, 0), 0, r.out));
  EXPECT_EQ(r.sup.fault_reason(), fi::FaultReason::kHeartbeatTimeout);
  EXPECT_EQ(r.out.motors[0].mode, fi::MotorMode::kStopped);
  EXPECT_EQ(r.out.motors[1].mode, fi::MotorMode::kStopped);
}

TEST(RobotSupervisor, MotorFaultLatchesSafeAndNamesTheMotorAndCode) {
  Running r(load("sim_leg.yaml"));
  auto s = states(r.d, ++r.seq, 0);
  s.motors[1].fault = 38;  // over-temperature
  s.motors[1].mode = fi::MotorMode::kFault;
  ASSERT_TRUE(r.sup.on_motor_states(s, 0, r.out));
  EXPECT_EQ(r.sup.fault_reason(), fi::FaultReason::kMotorFault);
  EXPECT_EQ(r.sup.faulted_motor_id(), r.d.motors[1].id);
  EXPECT_EQ(r.sup.fault_code(), 38);
  // Latched: the controller's commands no longer pass.
  EXPECT_FALSE(r.sup.on_joint_commands(torque_cmds(r.d, 999, r.seq, {1.0, 1.0}), 0, r.out));
  EXPECT_EQ(r.sup.state(), fi::SupervisorState::kSafe);
}

TEST(RobotSupervisor, LimitCodesAboveNinetySixAreNotFaults) {
  Running r(load("sim_leg.yaml"));
  auto s = states(r.d, ++r.seq, 0);
  s.motors[0].fault = 102;  // max torque: the controller keeps running
  EXPECT_FALSE(r.sup.on_motor_states(s, 0, r.out));
  EXPECT_EQ(r.sup.state(), fi::SupervisorState::kRunning);
}

TEST(RobotSupervisor, StaleMotorBeyondTheLimitFaults) {
  Running r(load("sim_leg.yaml"));
  const auto limit = static_cast<std::uint32_t>(r.d.supervisor.stale_cycles_limit);
  ASSERT_GT(limit, 1u);
  auto s = states(r.d, ++r.seq, 0);
  s.motors[0].stale = 1;
  s.motors[0].consecutive_missed_replies =
      static_cast<decltype(s.motors[0].consecutive_missed_replies)>(limit - 1);
  EXPECT_FALSE(r.sup.on_motor_states(s, 0, r.out));
  s.seq = ++r.seq;
  s.motors[0].consecutive_missed_replies =
      static_cast<decltype(s.motors[0].consecutive_missed_replies)>(limit);
  EXPECT_TRUE(r.sup.on_motor_states(s, 0, r.out));
  EXPECT_EQ(r.sup.fault_reason(), fi::FaultReason::kMotorStale);
  EXPECT_EQ(r.sup.faulted_motor_id(), r.d.motors[0].id);
}

TEST(RobotSupervisor, MeasuredVelocityAboveTheLimitFaults) {
  Running r(load("sim_leg.yaml"));
  EXPECT_TRUE(r.sup.on_motor_states(states(r.d, ++r.seq, 0, {0.0, 0.0}, {0.0, 31.0}), 0, r.out));
  EXPECT_EQ(r.sup.fault_reason(), fi::FaultReason::kLimitViolation);
}

TEST(RobotSupervisor, ShutdownStopsEveryMotor) {
  Running r(load("sim_leg.yaml"));
  r.sup.shutdown(0, r.out);
  EXPECT_EQ(r.sup.state(), fi::SupervisorState::kSafe);
  EXPECT_EQ(r.sup.fault_reason(), fi::FaultReason::kShutdown);
  EXPECT_EQ(r.out.motors[0].mode, fi::MotorMode::kStopped);
  EXPECT_EQ(r.out.motors[1].mode, fi::MotorMode::kStopped);
}

TEST(RobotSupervisor, ThermalEstimateFollowsTheFirstOrderResponse) {
  auto d = load("sim_leg.yaml");
  d.supervisor.max_winding_temp_C = 250.0;
  Running r(d);
  // x4114 class: R 0.06 Ω, Rth 0.67 K/W, Cth 80 J/K, 25 °C ambient. 20 A q current for 2 s at 1 kHz.
  const double p = 1.5 * 0.06 * 20.0 * 20.0, tau = 0.67 * 80.0;
  for (int k = 0; k < 2000; ++k) {
    auto s = states(r.d, ++r.seq, 0);
    s.motors[0].q_current_A = 20.0;
    r.sup.on_motor_states(s, 0, r.out);
  }
  const double exact = 25.0 + p * 0.67 * (1.0 - std::exp(-2.0 / tau));
  EXPECT_NEAR(r.sup.thermal_estimate_C(0), exact, 0.01 * (exact - 25.0));
}

TEST(RobotSupervisor, ThermalModelDeratesThenFaults) {
  auto d = load("sim_leg.yaml");
  d.supervisor.max_winding_temp_C = 30.0;  // derating from 20 °C: already below ambient 25 °C → half
  d.motors[0].current_limit_A = 100.0;
  Running r(d);
  r.cycle({1.4, 0.0});
  // Scale (30 − 25)/(30 − 20) = 0.5 of the 1.5 N·m limit.
  EXPECT_NEAR(r.out.motors[0].feedforward_torque_Nm, 0.75, 1e-3);
  for (int k = 0; k < 20000 && r.sup.state() == fi::SupervisorState::kRunning; ++k) r.cycle({0.1, 0.1}, 30.0);
  EXPECT_EQ(r.sup.fault_reason(), fi::FaultReason::kOverTemperature);
}
