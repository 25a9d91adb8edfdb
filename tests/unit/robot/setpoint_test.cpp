// Setpoints through the robot: the supervisor vets them against the deployment's limits (clamps, reports
// motor, field, requested and applied value, rejects what cannot be vetted), and the controller uses the
// vetted reference (joint spring-damper; Cartesian leg held in joint space with JᵀKJ/JᵀDJ at the
// trajectory centre plus gravity), holds a setpoint that timed out, and ignores setpoints when disabled.
// Expected values are computed here from the deployment's numbers and the laws written out.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "focrt/robot/impedance.hpp"
#include "focrt/robot/supervisor.hpp"
#include "test_util.hpp"

namespace fr = focrt::robot;
namespace fi = focrt::interfaces;
using namespace robot_test;  // load, states, kMs

namespace {

fi::JointSetpoints setpoints(std::initializer_list<fi::JointSetpoint> joints, std::int64_t receive_ns = 0,
                             std::uint64_t seq = 1) {
  fi::JointSetpoints s;
  s.seq = seq;
  s.receive_time_ns = receive_ns;
  for (const auto& j : joints) s.joints[s.joint_count++] = j;
  return s;
}

fi::JointSetpoint sp(std::uint8_t id, double pos, double vel = 0.0, double ff = 0.0) {
  fi::JointSetpoint j;
  j.motor_id = id;
  j.position_rad = pos;
  j.velocity_rad_s = vel;
  j.feedforward_torque_Nm = ff;
  return j;
}

focrt::config::Deployment leg_with_setpoints() {
  auto d = load("sim_leg.yaml");
  for (auto& m : d.motors) m.firmware = {};
  d.telemetry.setpoints_enabled = true;
  return d;
}

fr::Supervisor supervisor(const focrt::config::Deployment& d) {
  auto s = fr::Supervisor::create(d, 1000.0);
  EXPECT_TRUE(s.ok()) << s.error();
  return std::move(*s);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Supervisor
TEST(SupervisorSetpoints, InRangeSetpointPassesUnchangedAndIsCountedVetted) {
  const auto d = leg_with_setpoints();
  auto sup = supervisor(d);
  fi::JointSetpoints out;
  ASSERT_TRUE(sup.on_setpoints(setpoints({sp(1, 0.4, 1.0, 0.2), sp(2, -1.0)}, 77, 5), out));
  EXPECT_EQ(out.joint_count, 2u);
  EXPECT_EQ(out.source_seq, 5u);
  EXPECT_EQ(out.receive_time_ns, 77);
  EXPECT_EQ(out.joints[0].motor_id, 1);
  EXPECT_EQ(out.joints[0].position_rad, 0.4);
  EXPECT_EQ(out.joints[0].velocity_rad_s, 1.0);
  EXPECT_EQ(out.joints[0].feedforward_torque_Nm, 0.2);
  EXPECT_EQ(out.joints[0].clamped, 0);
  EXPECT_EQ(out.joints[1].position_rad, -1.0);
  fi::SupervisorStatus st;
  sup.fill_status(st, 0);
  EXPECT_EQ(st.setpoints_vetted, 1u);
  EXPECT_EQ(st.setpoints_clamped, 0u);
  EXPECT_EQ(st.last_setpoint_clamp_motor_id, 0);
  EXPECT_EQ(st.motors[0].flags & fi::kFlagSetpointClamped, 0);
}

TEST(SupervisorSetpoints, PositionBeyondTheJointLimitIsClampedAndReportedWithMotorAndValues) {
  const auto d = leg_with_setpoints();
  auto sup = supervisor(d);
  const double knee_max = d.motors[1].position_max_rad;  // 2.8 rad in sim_leg.yaml
  fi::JointSetpoints out;
  ASSERT_TRUE(sup.on_setpoints(setpoints({sp(1, 0.1), sp(2, knee_max + 0.7)}), out));
  EXPECT_EQ(out.joints[1].position_rad, knee_max);
  EXPECT_EQ(out.joints[1].clamped, fi::kSetpointClampedPosition);
  EXPECT_EQ(out.joints[0].clamped, 0);
  fi::SupervisorStatus st;
  sup.fill_status(st, 0);
  EXPECT_EQ(st.setpoints_vetted, 1u);
  EXPECT_EQ(st.setpoints_clamped, 1u);
  EXPECT_EQ(st.last_setpoint_clamp_motor_id, 2);
  EXPECT_EQ(st.last_setpoint_clamp_field, fi::SetpointField::kPosition);
  EXPECT_DOUBLE_EQ(st.last_setpoint_clamp_requested, knee_max + 0.7);
  EXPECT_DOUBLE_EQ(st.last_setpoint_clamp_applied, knee_max);
  EXPECT_NE(st.motors[1].flags & fi::kFlagSetpointClamped, 0);
  EXPECT_EQ(st.motors[0].flags & fi::kFlagSetpointClamped, 0);
}

TEST(SupervisorSetpoints, PositionBelowTheLowerLimitIsClampedToIt) {
  const auto d = leg_with_setpoints();
  auto sup = supervisor(d);
  fi::JointSetpoints out;
  ASSERT_TRUE(sup.on_setpoints(setpoints({sp(1, -10.0)}), out));
  EXPECT_EQ(out.joints[0].position_rad, d.motors[0].position_min_rad);
}

TEST(SupervisorSetpoints, VelocityAboveTheLimitIsClampedToTheLimitWithItsSign) {
  const auto d = leg_with_setpoints();
  auto sup = supervisor(d);
  const double v_lim = d.motors[0].velocity_limit_rad_s;
  fi::JointSetpoints out;
  ASSERT_TRUE(sup.on_setpoints(setpoints({sp(1, 0.0, -3.0 * v_lim)}), out));
  EXPECT_EQ(out.joints[0].velocity_rad_s, -v_lim);
  EXPECT_EQ(out.joints[0].clamped, fi::kSetpointClampedVelocity);
  fi::SupervisorStatus st;
  sup.fill_status(st, 0);
  EXPECT_EQ(st.last_setpoint_clamp_field, fi::SetpointField::kVelocity);
  EXPECT_EQ(st.last_setpoint_clamp_motor_id, 1);
}

TEST(SupervisorSetpoints, FeedforwardTorqueIsClampedToTheSmallerOfTorqueAndCurrentLimits) {
  auto d = leg_with_setpoints();
  d.motors[0].current_limit_A = 2.0;  // Kt_q · 2 A below the 1.5 N·m torque limit
  auto sup = supervisor(d);
  const double lim = sup.torque_limit_now_Nm(0);
  const double kt = sup.limits(0).kt_Nm_A;
  ASSERT_LT(kt * 2.0, 1.5);
  EXPECT_NEAR(lim, kt * 2.0, 1e-12);
  fi::JointSetpoints out;
  ASSERT_TRUE(sup.on_setpoints(setpoints({sp(1, 0.0, 0.0, 1.4)}), out));
  EXPECT_NEAR(out.joints[0].feedforward_torque_Nm, kt * 2.0, 1e-12);
  EXPECT_EQ(out.joints[0].clamped, fi::kSetpointClampedTorque);
}

TEST(SupervisorSetpoints, SampleNamingAnUnknownMotorIsRejectedWhole) {
  const auto d = leg_with_setpoints();
  auto sup = supervisor(d);
  fi::JointSetpoints out;
  EXPECT_FALSE(sup.on_setpoints(setpoints({sp(1, 0.1), sp(9, 0.2)}), out));
  fi::SupervisorStatus st;
  sup.fill_status(st, 0);
  EXPECT_EQ(st.setpoints_rejected, 1u);
  EXPECT_EQ(st.setpoints_vetted, 0u);
}

TEST(SupervisorSetpoints, NonFiniteRepeatedOrEmptySamplesAreRejected) {
  const auto d = leg_with_setpoints();
  auto sup = supervisor(d);
  fi::JointSetpoints out;
  EXPECT_FALSE(sup.on_setpoints(setpoints({sp(1, std::nan(""))}), out));
  EXPECT_FALSE(sup.on_setpoints(setpoints({sp(1, 0.0, INFINITY)}), out));
  EXPECT_FALSE(sup.on_setpoints(setpoints({sp(2, 0.1), sp(2, 0.2)}), out));
  EXPECT_FALSE(sup.on_setpoints(setpoints({}), out));
  auto other_version = setpoints({sp(1, 0.1)});
  other_version.version = fi::JointSetpoints::kVersion + 1;
  EXPECT_FALSE(sup.on_setpoints(other_version, out));
  fi::SupervisorStatus st;
  sup.fill_status(st, 0);
  EXPECT_EQ(st.setpoints_rejected, 5u);
}

TEST(SupervisorSetpoints, ClampFlagClearsWhenTheNextSetpointIsInRange) {
  const auto d = leg_with_setpoints();
  auto sup = supervisor(d);
  fi::JointSetpoints out;
  ASSERT_TRUE(sup.on_setpoints(setpoints({sp(2, 5.0)}), out));
  ASSERT_TRUE(sup.on_setpoints(setpoints({sp(2, 1.0)}), out));
  fi::SupervisorStatus st;
  sup.fill_status(st, 0);
  EXPECT_EQ(st.motors[1].flags & fi::kFlagSetpointClamped, 0);
  EXPECT_EQ(st.setpoints_clamped, 1u);  // the count and the last clamp stay
  EXPECT_EQ(st.last_setpoint_clamp_motor_id, 2);
}

// ---------------------------------------------------------------------------------------------------------
// Controller
TEST(ImpedanceSetpoints, DisabledControllerIgnoresSetpointsAndFollowsItsTrajectory) {
  auto d = load("sim_single_motor.yaml");
  ASSERT_FALSE(d.telemetry.setpoints_enabled);
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok()) << c.error();
  fi::JointCommands with, without;
  auto ref = fr::ImpedanceController::create(d);
  c->on_setpoints(setpoints({sp(1, 2.0)}));
  c->update(states(d, 1, 1'250'000'000, {0.1}), with);
  ref->update(states(d, 1, 1'250'000'000, {0.1}), without);
  EXPECT_FALSE(c->setpoint_mode());
  EXPECT_EQ(with.joints[0].feedforward_torque_Nm, without.joints[0].feedforward_torque_Nm);
}

TEST(ImpedanceSetpoints, JointControllerUsesTheSetpointAsItsSpringDamperReference) {
  auto d = load("sim_single_motor.yaml");
  d.telemetry.setpoints_enabled = true;
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok()) << c.error();
  const std::int64_t t = 3'000 * kMs;
  c->on_setpoints(setpoints({sp(1, 0.3, 0.5, 0.02)}, t - 5 * kMs));
  fi::JointCommands out;
  c->update(states(d, 1, t, {0.1}, {0.2}), out);
  // kp 1.0, kd 0.02 in sim_single_motor.yaml; the sine target no longer matters.
  const double expected = 1.0 * (0.3 - 0.1) + 0.02 * (0.5 - 0.2) + 0.02;
  EXPECT_TRUE(c->setpoint_mode());
  EXPECT_NEAR(out.joints[0].feedforward_torque_Nm, expected, 1e-12);
}

TEST(ImpedanceSetpoints, SetpointOlderThanTheTimeoutIsHeldAtItsPositionWithoutVelocityOrFeedforward) {
  auto d = load("sim_single_motor.yaml");
  d.telemetry.setpoints_enabled = true;
  d.telemetry.setpoint_timeout_s = 0.1;
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok());
  const std::int64_t received = 1'000 * kMs;
  c->on_setpoints(setpoints({sp(1, 0.3, 0.5, 0.02)}, received));
  fi::JointCommands fresh, stale;
  c->update(states(d, 1, received + 99 * kMs, {0.1}, {0.2}), fresh);
  c->update(states(d, 2, received + 101 * kMs, {0.1}, {0.2}), stale);
  EXPECT_NEAR(fresh.joints[0].feedforward_torque_Nm, 1.0 * 0.2 + 0.02 * 0.3 + 0.02, 1e-12);
  EXPECT_NEAR(stale.joints[0].feedforward_torque_Nm, 1.0 * (0.3 - 0.1) + 0.02 * (0.0 - 0.2), 1e-12);
  EXPECT_GT(c->setpoint_timeouts(), 0u);
}

TEST(ImpedanceSetpoints, JointsASetpointDoesNotNameHoldWhereTheyWereWhenSetpointModeBegan) {
  auto d = leg_with_setpoints();
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok()) << c.error();
  fi::JointCommands out;
  c->on_setpoints(setpoints({sp(2, 1.2)}, 10 * kMs));
  c->update(states(d, 1, 10 * kMs, {-0.4, 1.0}), out);
  EXPECT_DOUBLE_EQ(c->setpoint_reference(0).position_rad, -0.4);
  EXPECT_DOUBLE_EQ(c->setpoint_reference(1).position_rad, 1.2);
  // Later states do not move the hip's reference.
  c->update(states(d, 2, 11 * kMs, {-0.3, 1.1}), out);
  EXPECT_DOUBLE_EQ(c->setpoint_reference(0).position_rad, -0.4);
}

TEST(ImpedanceSetpoints, CartesianLegIsHeldInJointSpaceWithTheStiffnessMappedAtTheTrajectoryCentre) {
  auto d = leg_with_setpoints();
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok()) << c.error();
  // Independent: IK of the trajectory centre (knee forward), finite-difference Jacobian there,
  // Kq = JᵀKJ, Dq = JᵀDJ, gravity of the point masses at the measured posture.
  const auto& cc = d.controller.cartesian;
  const double l1 = cc.link_lengths_m[0], l2 = cc.link_lengths_m[1];
  const double x = cc.trajectory.center_m[0], z = cc.trajectory.center_m[1];
  const double q2c = std::acos((x * x + z * z - l1 * l1 - l2 * l2) / (2 * l1 * l2));
  const double q1c = std::atan2(x, -z) - std::atan2(l2 * std::sin(q2c), l1 + l2 * std::cos(q2c));
  auto fk = [&](const fr::Vec2& a) {
    return fr::Vec2(l1 * std::sin(a(0)) + l2 * std::sin(a(0) + a(1)),
                    -l1 * std::cos(a(0)) - l2 * std::cos(a(0) + a(1)));
  };
  ASSERT_NEAR((fk(fr::Vec2(q1c, q2c)) - fr::Vec2(x, z)).norm(), 0.0, 1e-9);
  fr::Mat2 j;
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    fr::Vec2 dq = fr::Vec2::Zero();
    dq(k) = h;
    j.col(k) = (fk(fr::Vec2(q1c, q2c) + dq) - fk(fr::Vec2(q1c, q2c) - dq)) / (2 * h);
  }
  const fr::Mat2 kq = j.transpose() * fr::Vec2(cc.stiffness_N_m[0], cc.stiffness_N_m[1]).asDiagonal() * j;
  const fr::Mat2 dq = j.transpose() * fr::Vec2(cc.damping_Ns_m[0], cc.damping_Ns_m[1]).asDiagonal() * j;
  EXPECT_NEAR((c->setpoint_stiffness() - kq).norm(), 0.0, 1e-6);

  // A straight leg (q = 0, where JᵀKJ would be singular) is pulled to the setpoint in both joints.
  const fr::Vec2 q(0.0, 0.0), qd(0.1, -0.2), qref(0.05, 0.1), tau_ff(0.01, -0.02);
  c->on_setpoints(setpoints({sp(1, qref(0), 0.0, tau_ff(0)), sp(2, qref(1), 0.0, tau_ff(1))}, 5 * kMs));
  fi::JointCommands out;
  c->update(states(d, 1, 5 * kMs, {q(0), q(1)}, {qd(0), qd(1)}), out);
  const double g = d.simulation.leg.gravity_m_s2, m1 = cc.link_masses_kg[0], m2 = cc.link_masses_kg[1];
  const fr::Vec2 grav((m1 + m2) * g * l1 * std::sin(q(0)) + m2 * g * l2 * std::sin(q(0) + q(1)),
                      m2 * g * l2 * std::sin(q(0) + q(1)));
  const fr::Vec2 tau = kq * (qref - q) + dq * (fr::Vec2::Zero() - qd) + grav + tau_ff;
  EXPECT_NEAR(out.joints[0].feedforward_torque_Nm, tau(0), 1e-6);
  EXPECT_NEAR(out.joints[1].feedforward_torque_Nm, tau(1), 1e-6);
  EXPECT_GT(std::abs(out.joints[1].feedforward_torque_Nm), 0.0);
}

TEST(ImpedanceSetpoints, NonFiniteOrUnknownEntriesNeverReachTheCommands) {
  auto d = load("sim_single_motor.yaml");
  d.telemetry.setpoints_enabled = true;
  auto c = fr::ImpedanceController::create(d);
  ASSERT_TRUE(c.ok());
  c->on_setpoints(setpoints({sp(1, std::nan("")), sp(7, 1.0)}));
  EXPECT_FALSE(c->setpoint_mode());
  fi::JointCommands out;
  c->update(states(d, 1, 0, {0.1}), out);
  EXPECT_TRUE(std::isfinite(out.joints[0].feedforward_torque_Nm));
}
