// Physics of the PMSM plant against closed-form solutions and conservation laws computed here.
#include "focrt/motor/pmsm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "focrt/motor/presets.hpp"

namespace fm = focrt::motor;

namespace {

constexpr double kPi = std::numbers::pi;

fm::MotorParams<double> no_friction(fm::MotorParams<double> p) {
  p.viscous_Nms_rad = 0.0;
  p.coulomb_Nm = 0.0;
  return p;
}

// Stationary voltage of a constant dq voltage at the rotor angle of a state (test's own inverse Park).
fm::AlphaBeta<double> dq_voltage_at(const fm::MotorParams<double>& p, const fm::PmsmState<double>& x,
                                    double vd, double vq) {
  const double th = p.pole_pairs * x.theta_mech_rad;
  return {vd * std::cos(th) - vq * std::sin(th), vd * std::sin(th) + vq * std::cos(th)};
}

}  // namespace

TEST(Pmsm, LockedRotorDAxisStepFollowsRlExponential) {
  auto p = fm::x4114_class<double>();
  p.resistance_tempco_per_K = 0.0;
  fm::Pmsm<double> m(p);
  m.lock_speed(0.0);
  const double v = 0.6;  // along phase a = d axis at theta = 0
  const double tau = p.ld_H / p.resistance_ohm;
  const double dt = 25e-6;
  double worst = 0.0;
  for (int k = 1; k <= 200; ++k) {
    m.step(fm::AlphaBeta<double>{v, 0.0}, 0.0, dt, 4);
    const double t = k * dt;
    const double expect = v / p.resistance_ohm * (1.0 - std::exp(-t / tau));
    worst = std::max(worst, std::fabs(m.state().id_A - expect));
  }
  EXPECT_LT(worst, 1e-9 * v / p.resistance_ohm);
  EXPECT_NEAR(m.state().iq_A, 0.0, 1e-12);
}

TEST(Pmsm, LockedRotorQAxisStepUsesLq) {
  auto p = fm::ipm_servo_class<double>();
  p.resistance_tempco_per_K = 0.0;
  fm::Pmsm<double> m(p);
  m.lock_speed(0.0);
  const double v = 2.0;  // along beta = q axis at theta = 0
  const double t = 1e-3;
  for (int k = 0; k < 40; ++k) m.step(fm::AlphaBeta<double>{0.0, v}, 0.0, 25e-6, 4);
  EXPECT_NEAR(m.state().iq_A, v / p.resistance_ohm * (1.0 - std::exp(-t * p.resistance_ohm / p.lq_H)), 1e-8);
}

TEST(Pmsm, Rk4ErrorFallsSixteenfoldWhenStepHalves) {
  // A spinning, accelerating rotor under a stationary voltage: stiff electrical, fast-turning frame.
  auto p = no_friction(fm::x4114_class<double>());
  auto run = [&](int substeps) {
    fm::Pmsm<double> m(p);
    m.set_state({0.0, 0.0, 300.0, 0.3, 0});
    for (int k = 0; k < 80; ++k) {
      const double th = p.pole_pairs * m.state().theta_mech_rad + kPi / 2;
      m.step(fm::AlphaBeta<double>{4.0 * std::cos(th), 4.0 * std::sin(th)}, 0.0, 25e-6, substeps);
    }
    return m.state();
  };
  const auto ref = run(256);
  const auto coarse = run(2);
  const auto fine = run(4);
  const double e_coarse = std::hypot(coarse.id_A - ref.id_A, coarse.iq_A - ref.iq_A);
  const double e_fine = std::hypot(fine.id_A - ref.id_A, fine.iq_A - ref.iq_A);
  EXPECT_GT(e_coarse / e_fine, 12.0);  // 4th order: 16 asymptotically
  EXPECT_LT(e_fine, 1e-3);             // amperes, after 2 ms at 12.5 us per RK4 step
}

TEST(Pmsm, SteadyStateSatisfiesSeedVoltageEquations) {
  auto p = fm::ipm_servo_class<double>();  // salient, so Ld and Lq both matter
  p.resistance_tempco_per_K = 0.0;
  fm::Pmsm<double> m(p);
  const double w_mech = 200.0;
  m.lock_speed(w_mech);
  const double w = p.pole_pairs * w_mech;
  const double id = -3.0;
  const double iq = 5.0;
  const double vd = p.resistance_ohm * id - w * p.lq_H * iq;
  const double vq = p.resistance_ohm * iq + w * p.ld_H * id + w * p.flux_linkage_Wb;
  for (int k = 0; k < 20000; ++k) {  // 50 ms >> L/R = 3 ms
    m.substep([&](const fm::PmsmState<double>& x) { return dq_voltage_at(p, x, vd, vq); }, 0.0, 2.5e-6);
  }
  EXPECT_NEAR(m.state().id_A, id, 1e-6);
  EXPECT_NEAR(m.state().iq_A, iq, 1e-6);
}

TEST(Pmsm, TorqueFromAccelerationMatchesDqTorqueFormula) {
  auto p = no_friction(fm::ipm_servo_class<double>());
  p.resistance_tempco_per_K = 0.0;
  fm::Pmsm<double> m(p);
  const double id = -4.0;
  const double iq = 6.0;
  m.set_state({id, iq, 0.0, 0.0, 0});
  // Hold the currents (v = R i at standstill) and measure the acceleration the rotor gets.
  const double h = 1e-7;
  m.substep(
      [&](const fm::PmsmState<double>& x) {
        return dq_voltage_at(p, x, p.resistance_ohm * id, p.resistance_ohm * iq);
      },
      0.0, h);
  const double torque_measured = p.inertia_kgm2 * m.state().omega_mech_rad_s / h;
  const double torque_formula = 1.5 * p.pole_pairs * (p.flux_linkage_Wb * iq + (p.ld_H - p.lq_H) * id * iq);
  EXPECT_NEAR(torque_measured, torque_formula, 1e-4 * std::fabs(torque_formula));
  EXPECT_NEAR(m.torque_Nm(), torque_formula, 1e-4 * std::fabs(torque_formula));
}

TEST(Pmsm, BackEmfPeakIsLambdaOmegaAndLineLineIsSqrt3Times) {
  const auto p = fm::x4114_class<double>();
  fm::Pmsm<double> m(p);
  const double w_mech = 500.0;
  m.lock_speed(w_mech);
  double peak = 0.0;
  double peak_ll = 0.0;
  for (int k = 0; k < 3600; ++k) {
    fm::PmsmState<double> s{0.0, 0.0, w_mech, 2.0 * kPi * k / 3600.0 / p.pole_pairs, 0};
    m.set_state(s);
    const auto e = m.back_emf_abc();
    peak = std::max(peak, std::fabs(e.a));
    peak_ll = std::max(peak_ll, std::fabs(e.a - e.b));
  }
  const double lambda_omega = p.flux_linkage_Wb * p.pole_pairs * w_mech;
  EXPECT_NEAR(peak, lambda_omega, 1e-6 * lambda_omega);
  EXPECT_NEAR(peak_ll, std::sqrt(3.0) * lambda_omega, 1e-5 * lambda_omega);
  // KV definition: line-line peak per mechanical rpm.
  EXPECT_NEAR(w_mech * 60.0 / (2.0 * kPi) / peak_ll, fm::kv_rpm_V(p), 1e-3 * fm::kv_rpm_V(p));
}

TEST(Pmsm, BackEmfOpposesCurrentAtStandstillVoltage) {
  // At speed with zero applied voltage, the back-EMF drives the short-circuit current; steady state solves
  // 0 = R id - w Lq iq, 0 = R iq + w Ld id + w lambda.
  auto p = fm::ipm_servo_class<double>();
  p.resistance_tempco_per_K = 0.0;
  fm::Pmsm<double> m(p);
  const double wm = 100.0;
  m.lock_speed(wm);
  for (int k = 0; k < 20000; ++k) {
    m.substep([](const fm::PmsmState<double>&) { return fm::AlphaBeta<double>{}; }, 0.0, 2.5e-6);
  }
  const double w = p.pole_pairs * wm;
  const double r = p.resistance_ohm;
  const double den = r * r + w * w * p.ld_H * p.lq_H;
  EXPECT_NEAR(m.state().id_A, -w * w * p.lq_H * p.flux_linkage_Wb / den, 1e-6);
  EXPECT_NEAR(m.state().iq_A, -w * p.flux_linkage_Wb * r / den, 1e-6);
}

struct EnergyAccount {
  double in_J;
  double out_J;  // copper + friction + load + change of magnetic and kinetic energy
  double final_speed_mech_rad_s;
};

// Drives the rotor with a voltage vector at a fixed angle ahead of d (held per PWM period, as an inverter
// would), accounting every energy flow with the test's own formulas.
static EnergyAccount run_energy_account(const fm::MotorParams<double>& p, double volts, double angle_rad,
                                        double load) {
  fm::Pmsm<double> m(p);
  const double ts = 25e-6;
  const int n = 8;
  const double h = ts / n;
  double e_in = 0.0, e_cu = 0.0, e_fric = 0.0, e_load = 0.0;
  auto mag = [&](const fm::PmsmState<double>& s) {
    return 0.75 * (p.ld_H * s.id_A * s.id_A + p.lq_H * s.iq_A * s.iq_A);
  };
  auto kin = [&](const fm::PmsmState<double>& s) {
    return 0.5 * p.inertia_kgm2 * s.omega_mech_rad_s * s.omega_mech_rad_s;
  };
  auto phase_power = [&](fm::AlphaBeta<double> v, const fm::PmsmState<double>& s) {
    // Test's own abc path: phase voltages and currents, summed v_x i_x.
    const double th = p.pole_pairs * s.theta_mech_rad;
    double sum = 0.0;
    const double phases[3] = {0.0, -2.0 * kPi / 3.0, 2.0 * kPi / 3.0};
    for (double off : phases) {
      const double i_x = s.id_A * std::cos(th + off) - s.iq_A * std::sin(th + off);
      const double v_x = v.alpha * std::cos(off) - v.beta * std::sin(off);  // inverse Clarke
      sum += v_x * i_x;
    }
    return sum;
  };
  const auto s_begin = m.state();
  for (int k = 0; k < 8000; ++k) {  // 0.2 s: spins up to a few hundred rad/s
    const auto s0 = m.state();
    const double th = p.pole_pairs * s0.theta_mech_rad + angle_rad;
    const fm::AlphaBeta<double> v{volts * std::cos(th), volts * std::sin(th)};
    for (int j = 0; j < n; ++j) {
      const auto a = m.state();
      const double r = m.resistance_ohm();
      m.step(v, load, h, 1);
      const auto b = m.state();
      e_in += 0.5 * h * (phase_power(v, a) + phase_power(v, b));
      e_cu += 0.5 * h * 1.5 * r * (a.id_A * a.id_A + a.iq_A * a.iq_A + b.id_A * b.id_A + b.iq_A * b.iq_A);
      e_fric += 0.5 * h *
                (p.viscous_Nms_rad *
                     (a.omega_mech_rad_s * a.omega_mech_rad_s + b.omega_mech_rad_s * b.omega_mech_rad_s) +
                 p.coulomb_Nm * (std::fabs(a.omega_mech_rad_s) + std::fabs(b.omega_mech_rad_s)));
      e_load += 0.5 * h * load * (a.omega_mech_rad_s + b.omega_mech_rad_s);
    }
  }
  const auto s_end = m.state();
  const double stored = mag(s_end) - mag(s_begin) + kin(s_end) - kin(s_begin);
  return {e_in, e_cu + e_fric + e_load + stored, s_end.omega_mech_rad_s};
}

TEST(Pmsm, EnergyBalanceHoldsWithinHalfPercent) {
  auto p = fm::x4114_class<double>();
  p.coulomb_Nm = 0.01;
  p.viscous_Nms_rad = 2e-5;
  const auto e = run_energy_account(p, 3.0, kPi / 2 + 0.3, 0.02);
  ASSERT_GT(e.final_speed_mech_rad_s, 100.0);
  EXPECT_NEAR(e.out_J, e.in_J, 0.005 * e.in_J);
  EXPECT_NEAR(e.out_J, e.in_J, 0.0005 * e.in_J);  // in fact far better than the required 0.5 %
}

TEST(Pmsm, EnergyBalanceHoldsForTheSalientMotorWithReluctanceTorque) {
  // Voltage 40 degrees past q drives negative i_d, so (Ld - Lq) id iq carries a real share of the torque.
  auto p = fm::ipm_servo_class<double>();
  const auto e = run_energy_account(p, 12.0, kPi / 2 + 0.7, 0.05);
  ASSERT_GT(e.final_speed_mech_rad_s, 20.0);
  EXPECT_NEAR(e.out_J, e.in_J, 0.0005 * e.in_J);
}

TEST(Pmsm, CoulombViscousSpinDownFollowsAnalyticAndStopsWithoutChatter) {
  auto p = fm::x4114_class<double>();
  p.flux_linkage_Wb = 0.0;  // no back-EMF, so zero voltage leaves zero current: pure mechanics
  p.coulomb_Nm = 0.004;
  p.viscous_Nms_rad = 2e-5;
  fm::Pmsm<double> m(p);
  const double w0 = 50.0;
  m.set_state({0.0, 0.0, w0, 0.0, 0});
  const double a = p.viscous_Nms_rad / p.inertia_kgm2;
  const double c = p.coulomb_Nm / p.viscous_Nms_rad;
  const double t_stop = std::log(1.0 + w0 / c) / a;
  const double dt = 25e-6;
  double t = 0.0;
  double worst = 0.0;
  double t_zero = -1.0;
  int sign_changes = 0;
  while (t < t_stop + 0.5) {
    m.step(fm::AlphaBeta<double>{}, 0.0, dt, 2);
    t += dt;
    const double w = m.state().omega_mech_rad_s;
    if (w < 0.0) ++sign_changes;
    if (t < t_stop - dt) worst = std::max(worst, std::fabs(w - ((w0 + c) * std::exp(-a * t) - c)));
    if (w == 0.0 && t_zero < 0.0) t_zero = t;
    if (t_zero > 0.0) {
      EXPECT_EQ(w, 0.0) << "moved again at t = " << t;
    }
  }
  EXPECT_LT(worst, 1e-6 * w0);
  EXPECT_NEAR(t_zero, t_stop, 2.0 * dt);
  EXPECT_EQ(sign_changes, 0);
}

TEST(Pmsm, StictionHoldsBelowCoulombAndBreaksAwayAbove) {
  auto p = fm::x4114_class<double>();
  p.flux_linkage_Wb = 0.0;
  p.viscous_Nms_rad = 0.0;
  fm::Pmsm<double> m(p);
  for (int k = 0; k < 4000; ++k) m.step(fm::AlphaBeta<double>{}, 0.9 * p.coulomb_Nm, 25e-6, 2);
  EXPECT_EQ(m.state().omega_mech_rad_s, 0.0);
  EXPECT_EQ(m.state().theta_mech_rad, 0.0);
  const double load = 3.0 * p.coulomb_Nm;  // load pushes negative
  const double t = 0.01;
  for (int k = 0; k < 400; ++k) m.step(fm::AlphaBeta<double>{}, load, 25e-6, 2);
  EXPECT_NEAR(m.state().omega_mech_rad_s, -(load - p.coulomb_Nm) / p.inertia_kgm2 * t, 1e-9);
}

TEST(Pmsm, FloatPlantTracksDoublePlant) {
  const auto pd = fm::x4114_class<double>();
  const auto pf = fm::x4114_class<float>();
  fm::Pmsm<double> md(pd);
  fm::Pmsm<float> mf(pf);
  double worst = 0.0;
  for (int k = 0; k < 4000; ++k) {  // 0.1 s, spins up
    const double th = pd.pole_pairs * md.state().theta_mech_rad + kPi / 2;
    md.step(fm::AlphaBeta<double>{1.5 * std::cos(th), 1.5 * std::sin(th)}, 0.0, 25e-6, 8);
    const float thf =
        static_cast<float>(pf.pole_pairs) * mf.state().theta_mech_rad + std::numbers::pi_v<float> / 2;
    mf.step(fm::AlphaBeta<float>{1.5f * std::cos(thf), 1.5f * std::sin(thf)}, 0.0f, 25e-6f, 8);
    worst = std::max(worst, std::fabs(static_cast<double>(mf.state().iq_A) - md.state().iq_A));
  }
  ASSERT_GT(md.state().omega_mech_rad_s, 50.0);
  EXPECT_LT(worst, 0.01 * std::fabs(md.state().iq_A) + 0.01);
  EXPECT_NEAR(static_cast<double>(mf.state().omega_mech_rad_s), md.state().omega_mech_rad_s,
              1e-3 * md.state().omega_mech_rad_s);
}

TEST(Pmsm, WindingHeatsTowardsSteadyStateWithThermalTimeConstant) {
  auto p = fm::x4114_class<double>();
  p.resistance_tempco_per_K = 0.0;
  p.thermal_capacity_J_K = 0.2;  // tau = 0.13 s keeps the run short; the law is the same
  fm::Pmsm<double> m(p);
  m.lock_speed(0.0);
  const double i = 20.0;
  const double v = p.resistance_ohm * i;
  const double tau = p.thermal_capacity_J_K * p.thermal_resistance_K_W;
  const double p_cu = 1.5 * p.resistance_ohm * i * i;
  m.set_state({i, 0.0, 0.0, 0.0, 0});
  const double dt = 25e-6;
  const int steps = static_cast<int>(std::lround(tau / dt));
  for (int k = 0; k < steps; ++k) m.step(fm::AlphaBeta<double>{v, 0.0}, 0.0, dt, 1);
  const double rise = m.winding_temp_C() - p.ambient_C;
  EXPECT_NEAR(rise, p_cu * p.thermal_resistance_K_W * (1.0 - std::exp(-1.0)), 0.002 * rise);
}

TEST(Pmsm, HotWindingHasHigherResistanceAndSettlesWhereLossBalancesCooling) {
  auto p = fm::gimbal_4822_class<double>();
  p.thermal_capacity_J_K = 0.05;  // tau = 64 ms keeps the run short
  fm::Pmsm<double> m(p);
  m.lock_speed(0.0);
  const double i = 11.0;
  // Fixed point of T = Tamb + 1.5 R(T) i^2 Rth with R(T) = R0 (1 + a (T - Tref)), solved here.
  const double k = 1.5 * i * i * p.thermal_resistance_K_W * p.resistance_ohm;
  const double t_ss = (p.ambient_C + k * (1.0 - p.resistance_tempco_per_K * p.resistance_ref_temp_C)) /
                      (1.0 - k * p.resistance_tempco_per_K);
  m.set_state({i, 0.0, 0.0, 0.0, 0});
  for (int n = 0; n < 40000; ++n) {  // 1 s, 15 tau; voltage re-trimmed to hold i as R rises
    const double v = m.resistance_ohm() * i;
    m.step(fm::AlphaBeta<double>{v, 0.0}, 0.0, 25e-6, 1);
  }
  EXPECT_NEAR(m.winding_temp_C(), t_ss, 0.5);
  EXPECT_NEAR(m.resistance_ohm(), p.resistance_ohm * (1.0 + p.resistance_tempco_per_K * (t_ss - 25.0)), 1e-3);
}
