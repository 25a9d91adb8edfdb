// Average inverter and freewheel (body-diode) model against circuit laws computed here.
#include "focrt/motor/inverter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "focrt/motor/presets.hpp"
#include "focrt/motor/sensors.hpp"

namespace fm = focrt::motor;

namespace {
constexpr double kTs = 25e-6;
constexpr double kPi = std::numbers::pi;

fm::MotorParams<double> fixed_r(fm::MotorParams<double> p) {
  p.resistance_tempco_per_K = 0.0;
  return p;
}
}  // namespace

TEST(Inverter, PhaseVoltagesArePoleVoltagesMinusTheirMean) {
  fm::Pmsm<double> m(fm::x4114_class<double>());
  fm::Inverter<double> inv;
  fm::Xorshift64 rng(7);
  for (int k = 0; k < 100; ++k) {
    const fm::Abc<double> d{rng.uniform<double>(), rng.uniform<double>(), rng.uniform<double>()};
    const auto out = inv.step(m, d, fm::GateState::kEnabled, 24.0, 0.0, kTs, 2);
    const double mean = 24.0 * (d.a + d.b + d.c) / 3.0;
    EXPECT_NEAR(out.phase_V.a + out.phase_V.b + out.phase_V.c, 0.0, 1e-12);
    EXPECT_NEAR(out.phase_V.a, 24.0 * d.a - mean, 1e-12);
    EXPECT_NEAR(out.phase_V.b, 24.0 * d.b - mean, 1e-12);
    EXPECT_NEAR(out.phase_V.c, 24.0 * d.c - mean, 1e-12);
  }
}

TEST(Inverter, CommonModeDutyDoesNotChangeTheMotorCurrent) {
  fm::Pmsm<double> m1(fm::x4114_class<double>());
  fm::Pmsm<double> m2(fm::x4114_class<double>());
  fm::Inverter<double> inv;
  for (int k = 0; k < 200; ++k) {
    inv.step(m1, {0.55, 0.45, 0.5}, fm::GateState::kEnabled, 24.0, 0.0, kTs, 4);
    inv.step(m2, {0.75, 0.65, 0.7}, fm::GateState::kEnabled, 24.0, 0.0, kTs, 4);
  }
  EXPECT_GT(std::fabs(m1.state().id_A), 1.0);
  EXPECT_NEAR(m1.state().id_A, m2.state().id_A, 1e-9);
  EXPECT_NEAR(m1.state().iq_A, m2.state().iq_A, 1e-9);
}

TEST(Inverter, SupplyPowerEqualsMotorTerminalPowerWithoutDeadTime) {
  fm::Pmsm<double> m(fm::x4114_class<double>());
  m.lock_speed(300.0);
  fm::Inverter<double> inv;
  for (int k = 0; k < 400; ++k) {
    const double th = m.theta_elec_rad() + kPi / 2;
    const fm::Abc<double> d{0.5 + 0.1 * std::cos(th), 0.5 + 0.1 * std::cos(th - 2 * kPi / 3),
                            0.5 + 0.1 * std::cos(th + 2 * kPi / 3)};
    const auto out = inv.step(m, d, fm::GateState::kEnabled, 24.0, 0.0, kTs, 8);
    EXPECT_NEAR(24.0 * out.bus_current_A, out.electrical_power_W,
                1e-6 * (1.0 + std::fabs(out.electrical_power_W)));
  }
}

TEST(Inverter, DeadTimeShiftsPoleVoltageAgainstTheCurrent) {
  fm::InverterParams<double> ip;
  ip.dead_time_s = 250e-9;
  fm::Pmsm<double> m(fm::x4114_class<double>());
  m.lock_speed(0.0);
  m.set_state({10.0, 0.0, 0.0, 0.0, 0});  // i_a = 10, i_b = i_c = -5
  fm::Inverter<double> inv(ip);
  const auto out = inv.step(m, {0.5, 0.5, 0.5}, fm::GateState::kEnabled, 24.0, 0.0, kTs, 1);
  const double dv = 250e-9 / kTs * 24.0;
  EXPECT_NEAR(out.pole_V.a, 12.0 - dv, 1e-12);
  EXPECT_NEAR(out.pole_V.b, 12.0 + dv, 1e-12);
  EXPECT_NEAR(out.pole_V.c, 12.0 + dv, 1e-12);
}

TEST(Inverter, BrakeShortsThePhasesAndGivesTheShortCircuitCurrent) {
  const auto p = fixed_r(fm::x4114_class<double>());
  fm::Pmsm<double> m(p);
  const double wm = 200.0;
  m.lock_speed(wm);
  fm::Inverter<double> inv;
  for (int k = 0; k < 4000; ++k) inv.step(m, {0.9, 0.1, 0.3}, fm::GateState::kBrake, 24.0, 0.0, kTs, 8);
  const double w = p.pole_pairs * wm;
  const double r = p.resistance_ohm;
  const double den = r * r + w * w * p.ld_H * p.lq_H;
  EXPECT_NEAR(m.state().id_A, -w * w * p.lq_H * p.flux_linkage_Wb / den, 1e-4);
  EXPECT_NEAR(m.state().iq_A, -w * p.flux_linkage_Wb * r / den, 1e-4);
  EXPECT_LT(m.torque_Nm(), 0.0);  // brakes
  EXPECT_EQ(inv.step(m, {}, fm::GateState::kBrake, 24.0, 0.0, kTs, 8).bus_current_A, 0.0);
}

TEST(Inverter, FreewheelCurrentsDecayIntoTheBusAndStayZeroBelowDiodeThreshold) {
  const auto p = fixed_r(fm::x4114_class<double>());
  fm::Pmsm<double> m(p);
  const double vbus = 24.0;
  // Line-line back-EMF peak sqrt(3) p lambda w = 60 % of the bus.
  const double wm = 0.6 * vbus / (std::sqrt(3.0) * p.pole_pairs * p.flux_linkage_Wb);
  m.lock_speed(wm);
  m.set_state({0.0, 20.0, wm, 0.1, 0});
  fm::Inverter<double> inv;
  double charge = 0.0;
  int k = 0;
  for (; k < 400; ++k) {
    const auto out = inv.step(m, {}, fm::GateState::kDisabled, vbus, 0.0, kTs, 8);
    charge += out.bus_current_A * kTs;
    if (out.phase_open[0] && out.phase_open[1] && out.phase_open[2]) break;
  }
  ASSERT_LT(k, 400) << "currents never reached zero";
  // The inductive energy 0.75 L i^2 = 9 mJ goes partly into the bus: charge flows back (negative).
  EXPECT_LT(charge, 0.0);
  // Upper bound on decay time: the slowest path (two phases in series against the bus) from 20 A.
  EXPECT_LT(k * kTs, 2.0 * p.ld_H * 20.0 / (vbus * (1.0 - 0.6)));
  for (int j = 0; j < 4000; ++j) {
    const auto out = inv.step(m, {}, fm::GateState::kDisabled, vbus, 0.0, kTs, 8);
    ASSERT_EQ(m.state().id_A, 0.0);
    ASSERT_EQ(m.state().iq_A, 0.0);
    ASSERT_EQ(out.bus_current_A, 0.0);
  }
}

TEST(Inverter, OpenCircuitLineVoltageIsTheLineBackEmf) {
  const auto p = fm::x4114_class<double>();
  fm::Pmsm<double> m(p);
  const double wm = 300.0;
  m.lock_speed(wm);
  fm::Inverter<double> inv;
  double peak_ll = 0.0;
  for (int k = 0; k < 400; ++k) {  // > one electrical period (1.9 ms)
    const auto out = inv.step(m, {}, fm::GateState::kDisabled, 24.0, 0.0, 5e-6, 1);
    peak_ll = std::max(peak_ll, std::fabs(out.pole_V.a - out.pole_V.b));
  }
  const double expect = std::sqrt(3.0) * p.pole_pairs * p.flux_linkage_Wb * wm;
  ASSERT_LT(expect, 24.0);
  EXPECT_NEAR(peak_ll, expect, 0.002 * expect);
  EXPECT_EQ(m.state().iq_A, 0.0);
}

TEST(Inverter, FreewheelRectifiesAndBrakesOnlyAboveLineBackEmfThreshold) {
  const auto p = fixed_r(fm::x4114_class<double>());
  const double vbus = 12.0;
  const double vf = fm::InverterParams<double>{}.diode_forward_V;
  const double w_threshold = (vbus + 2.0 * vf) / (std::sqrt(3.0) * p.pole_pairs * p.flux_linkage_Wb);
  auto run = [&](double wm, double& mean_bus_A, double& mean_torque_Nm) {
    fm::Pmsm<double> m(p);
    m.lock_speed(wm);
    fm::Inverter<double> inv;
    mean_bus_A = 0.0;
    mean_torque_Nm = 0.0;
    for (int k = 0; k < 4000; ++k) {  // 100 ms
      const auto out = inv.step(m, {}, fm::GateState::kDisabled, vbus, 0.0, kTs, 8);
      if (k >= 2000) {
        mean_bus_A += out.bus_current_A / 2000.0;
        mean_torque_Nm += m.torque_Nm() / 2000.0;
      }
    }
  };
  double bus = 0.0;
  double torque = 0.0;
  run(0.97 * w_threshold, bus, torque);
  EXPECT_EQ(bus, 0.0);
  EXPECT_EQ(torque, 0.0);
  run(1.3 * w_threshold, bus, torque);
  EXPECT_LT(bus, -0.1);      // charges the bus
  EXPECT_LT(torque, -1e-3);  // and brakes the rotor
}

TEST(Inverter, RectifiedPowerBalancesMechanicalInput) {
  // Above threshold, the power the dynamometer puts in (-torque * speed) equals the bus charging power plus
  // copper and diode losses; the bus power alone must be a fraction of it, never more.
  const auto p = fixed_r(fm::x4114_class<double>());
  fm::Pmsm<double> m(p);
  const double vbus = 12.0;
  const double wm = 1.5 * (vbus + 1.4) / (std::sqrt(3.0) * p.pole_pairs * p.flux_linkage_Wb);
  m.lock_speed(wm);
  fm::Inverter<double> inv;
  double e_mech = 0.0, e_bus = 0.0, e_cu = 0.0, e_term = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double cu0 = m.copper_loss_W();
    const double mech0 = -m.airgap_power_W();
    const auto out = inv.step(m, {}, fm::GateState::kDisabled, vbus, 0.0, kTs, 16);
    if (k < 2000) continue;
    e_mech += 0.5 * kTs * (mech0 - m.airgap_power_W());
    e_cu += 0.5 * kTs * (cu0 + m.copper_loss_W());
    e_bus += -out.bus_current_A * vbus * kTs;
    e_term += -out.electrical_power_W * kTs;
  }
  EXPECT_GT(e_bus, 0.0);
  EXPECT_LT(e_bus, e_mech);
  EXPECT_NEAR(e_term + e_cu, e_mech, 0.01 * e_mech);  // terminal power out = mechanical in - copper
}

TEST(Inverter, FloatingLegCarriesNoCurrentWhileTheOtherTwoDriveDc) {
  const auto p = fixed_r(fm::x4114_class<double>());
  fm::Pmsm<double> m(p);
  m.lock_speed(0.0);
  m.set_state({0.0, 8.0, 0.0, 0.2, 0});  // phase c carries current when its leg is released
  fm::Inverter<double> inv;
  const fm::Inverter<double>::LegMask legs{true, true, false};
  for (int k = 0; k < 2000; ++k)
    inv.step(m, {0.52, 0.48, 0.5}, fm::GateState::kEnabled, 24.0, 0.0, kTs, 8, legs);
  const auto i = m.current_abc();
  // Two phases in series across 0.04 * 24 V: i_a = -i_b = V / (2 R), phase c open.
  EXPECT_NEAR(i.a, 0.04 * 24.0 / (2.0 * p.resistance_ohm), 1e-6);
  EXPECT_NEAR(i.b, -i.a, 1e-9);
  EXPECT_NEAR(i.c, 0.0, 1e-9);
  EXPECT_TRUE(inv.phase_open()[2]);
}

TEST(Inverter, ReleasedLegFreewheelsItsCurrentThroughADiodeToZero) {
  const auto p = fixed_r(fm::x4114_class<double>());
  fm::Pmsm<double> m(p);
  m.lock_speed(0.0);
  m.set_state({-10.0, 0.0, 0.0, 0.0, 0});  // i_a = -10, i_b = i_c = +5
  fm::Inverter<double> inv;
  const fm::Inverter<double>::LegMask legs{true, true, false};
  const auto out = inv.step(m, {0.5, 0.5, 0.5}, fm::GateState::kEnabled, 24.0, 0.0, 2e-6, 2, legs);
  // i_c > 0 flows through the low-side diode: phase c pole sits at -Vf while it conducts.
  EXPECT_LT(out.pole_V.c, 0.0);
  int k = 0;
  while (!inv.phase_open()[2] && k < 100) {
    inv.step(m, {0.5, 0.5, 0.5}, fm::GateState::kEnabled, 24.0, 0.0, kTs, 8, legs);
    ++k;
  }
  EXPECT_LT(k, 100);
  EXPECT_NEAR(m.current_abc().c, 0.0, 1e-9);
}
