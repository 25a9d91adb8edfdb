// SimRig physics: reflected inertia through the gear, the leg held by gravity-balancing motor currents,
// and the prescribed rotor motion of the leg seen by the firmware's own encoder.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "focrt/motor/presets.hpp"
#include "focrt/sim/sim_rig.hpp"

namespace fs = focrt::sim;

namespace {

fs::SimMotor motor(std::uint8_t id, int direction, double gear) {
  fs::SimMotor m;
  m.id = id;
  m.direction = direction;
  m.gear_ratio = gear;
  m.params = focrt::motor::x4114_class<float>();
  return m;
}

focrt::fw::ServoCommand<float> current(float iq) {
  focrt::fw::ServoCommand<float> c;
  c.mode = focrt::fw::Mode::kCurrent;
  c.i_q_A = iq;
  c.watchdog_timeout_s = std::numeric_limits<float>::quiet_NaN();
  return c;
}

double kt() {
  const auto p = focrt::motor::x4114_class<double>();
  return 1.5 * p.pole_pairs * p.flux_linkage_Wb;
}

fs::SimRigConfig leg_config(int dir_hip, double gear_hip) {
  fs::SimRigConfig c;
  c.motors = {motor(1, dir_hip, gear_hip), motor(2, 1, 1.0)};
  c.load = fs::SimLoad::kLeg;
  c.leg.link_lengths_m = {0.12, 0.12};
  c.leg.link_masses_kg = {0.3, 0.2};
  c.leg.gravity_m_s2 = 9.81;
  c.leg.joint_damping_Nms_rad = {0.01, 0.01};
  c.leg_motors = {0, 1};
  return c;
}

}  // namespace

TEST(SimRig, InertiaLoadIsReflectedThroughTheGear) {
  fs::SimRigConfig c;
  constexpr double kGear = 4.0, kJload = 2e-3;
  c.motors = {motor(1, 1, kGear)};
  c.load = fs::SimLoad::kInertia;
  c.load_inertia_kgm2 = kJload;
  auto rig = fs::SimRig::create(c);
  ASSERT_TRUE(rig.ok()) << rig.error();
  auto& r = *rig.value();
  r.controller(0).sil().command(current(5.0f));
  r.run_periods(400);  // current settled, rotor under way
  const double w0 = r.joint_velocity_rad_s(0);
  r.run_periods(800);  // 20 ms
  const double a = (r.joint_velocity_rad_s(0) - w0) / 0.02;
  // Joint: (J_load + J_rotor N²) q̈ = N (Kt iq − τ_coulomb) (viscous and load damping are negligible here).
  const auto p = focrt::motor::x4114_class<double>();
  const double expected = kGear * (kt() * 5.0 - p.coulomb_Nm) / (kJload + p.inertia_kgm2 * kGear * kGear);
  EXPECT_NEAR(a, expected, 0.03 * expected);
}

TEST(SimRig, LegHeldByGravityBalancingCurrentsStaysPut) {
  constexpr double kGearHip = 2.0;
  auto rig = fs::SimRig::create(leg_config(-1, kGearHip));
  ASSERT_TRUE(rig.ok()) << rig.error();
  auto& r = *rig.value();
  fs::LegState s;
  s.q_rad = {0.4, -0.8};
  r.set_leg_state(s);
  // Gravity torques of this pose, computed here from the point masses.
  const double g = 9.81, l1 = 0.12, l2 = 0.12, m1 = 0.3, m2 = 0.2;
  const double s1 = std::sin(0.4), s12 = std::sin(0.4 - 0.8);
  const double g1 = (m1 + m2) * g * l1 * s1 + m2 * g * l2 * s12;
  const double g2 = m2 * g * l2 * s12;
  // τ_joint = direction · gear · Kt · iq.
  r.controller(0).sil().command(current(static_cast<float>(g1 / (-1.0 * kGearHip * kt()))));
  r.controller(1).sil().command(current(static_cast<float>(g2 / kt())));
  r.run_periods(4000);  // 0.1 s
  EXPECT_NEAR(r.joint_position_rad(0), 0.4, 0.01);
  EXPECT_NEAR(r.joint_position_rad(1), -0.8, 0.01);
}

TEST(SimRig, UnpoweredLegFallsAndTheFirmwareEncoderSeesTheLegThroughTheGear) {
  constexpr double kGearHip = 2.0;
  auto rig = fs::SimRig::create(leg_config(-1, kGearHip));
  ASSERT_TRUE(rig.ok()) << rig.error();
  auto& r = *rig.value();
  fs::LegState s;
  s.q_rad = {0.5, 0.0};
  r.set_leg_state(s);
  const double e0 = r.leg()->energy_J(r.leg_state());
  r.run_periods(8000);                              // 0.2 s of free swing (gates off)
  EXPECT_LT(r.joint_position_rad(0), 0.45);         // it fell towards straight down
  EXPECT_LT(r.leg()->energy_J(r.leg_state()), e0);  // damping and friction only take energy out
  // The firmware's position is the rotor's: direction · gear · q, in revolutions — up to the whole turns of
  // its power-up reading (it starts from the absolute encoder angle within one turn).
  const double q = r.joint_position_rad(0);
  const double fw_rev = static_cast<double>(r.controller(0).status().position_rev);
  EXPECT_NEAR(std::remainder(fw_rev - (-kGearHip * q / (2.0 * std::numbers::pi)), 1.0), 0.0, 2e-3);
}

// The deployment's direction and gear only say how the rotor is mounted: the same joint torques move the
// leg the same physical way. Two rigs whose hip is mounted either way round through the same 6:1 gear get
// the rotor currents that give the same joint torque (τ_joint = direction · gear · Kt · iq, so opposite
// currents), and their legs must follow one path; each firmware measures its own rotor, mirrored.
TEST(SimRig, LegMovesTheSameWayWhicheverWayTheRotorIsMounted) {
  constexpr double kGear = 6.0, kTauHip = 0.4;  // N·m at the hip: more than gravity holds there
  fs::LegState s;
  s.q_rad = {0.3, 0.6};
  std::array<std::array<double, 2>, 2> q_end{};
  for (const int dir : {1, -1}) {
    SCOPED_TRACE(dir);
    auto rig = fs::SimRig::create(leg_config(dir, kGear));
    ASSERT_TRUE(rig.ok()) << rig.error();
    auto& r = *rig.value();
    r.set_leg_state(s);
    r.controller(0).sil().command(current(static_cast<float>(kTauHip / (dir * kGear * kt()))));
    r.controller(1).sil().command(current(0.0f));
    r.run_periods(40);  // 1 ms: the firmware's first readings
    const double q0 = r.joint_position_rad(0);
    const double fw0 = static_cast<double>(r.controller(0).status().position_rev);
    r.run_periods(4000);  // 0.1 s
    const std::size_t k = dir > 0 ? 0 : 1;
    q_end[k] = {r.joint_position_rad(0), r.joint_position_rad(1)};
    // What this firmware measured: its own rotor, direction · gear turns per joint turn.
    const double fw1 = static_cast<double>(r.controller(0).status().position_rev);
    EXPECT_NEAR(fw1 - fw0, dir * kGear * (q_end[k][0] - q0) / (2.0 * std::numbers::pi), 2e-3);
  }
  EXPECT_GT(q_end[0][0] - 0.3, 0.05);  // the positive joint torque swung the hip forward
  EXPECT_NEAR(q_end[1][0], q_end[0][0], 1e-3);
  EXPECT_NEAR(q_end[1][1], q_end[0][1], 1e-3);
}

TEST(SimRig, FramesReachOnlyTheControllersTheyAreAddressedTo) {
  fs::SimRigConfig c;
  c.motors = {motor(1, 1, 1.0), motor(2, 1, 1.0)};
  auto rig = fs::SimRig::create(c);
  ASSERT_TRUE(rig.ok());
  auto& r = *rig.value();
  focrt::can::Frame f;
  f.id = 0x8002;  // host 0 -> servo 2, reply requested
  f.fd = true;
  f.len = 3;
  f.data[0] = 0x11;  // read one int8 register
  f.data[1] = 0x00;  // mode
  f.data[2] = 0x50;
  int replies = 0;
  std::uint32_t reply_id = 0;
  r.on_frame(0, f, [&](const focrt::can::Frame& reply) {
    ++replies;
    reply_id = reply.id;
  });
  EXPECT_EQ(replies, 1);
  EXPECT_EQ(reply_id, 0x0200u);  // servo 2 -> host 0
}

TEST(SimRig, RejectsARateThatIsNotWholePeriodsPerMillisecond) {
  fs::SimRigConfig c;
  c.motors = {motor(1, 1, 1.0)};
  c.pwm_rate_Hz = 33333.0;
  EXPECT_FALSE(fs::SimRig::create(c).ok());
}

TEST(SimRig, PrescribedRotorCouplingNeitherCreatesNorDestroysEnergy) {
  // Frictionless rotors and joints, gates off: the only energy store is the leg (+ reflected rotor inertia),
  // so a free swing must keep its energy; the coupling's one approximation (τ_e held over a period) is zero
  // here, and any error of the rotor prescription would show as a drift.
  auto c = leg_config(-1, 2.0);
  for (auto& m : c.motors) {
    m.params.coulomb_Nm = 0.0f;
    m.params.viscous_Nms_rad = 0.0f;
  }
  c.leg.joint_damping_Nms_rad = {0.0, 0.0};
  auto rig = fs::SimRig::create(c);
  ASSERT_TRUE(rig.ok()) << rig.error();
  auto& r = *rig.value();
  fs::LegState s;
  s.q_rad = {0.6, -0.3};
  r.set_leg_state(s);
  const double e0 = r.leg()->energy_J(r.leg_state());
  r.run_periods(20000);  // 0.5 s
  EXPECT_GT(std::fabs(r.leg_state().qd_rad_s[0]) + std::fabs(r.leg_state().q_rad[0] - 0.6),
            0.05);  // it moved
  EXPECT_NEAR(r.leg()->energy_J(r.leg_state()), e0, 1e-4 * e0);
}
