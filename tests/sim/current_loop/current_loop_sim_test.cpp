// Closed-loop current control (libs/foc) on the motor plant (libs/motor) at 40 kHz with the one-period
// computation delay of a real MCU: the current loop's figures, each against physics or the seed's
// equations computed here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "focrt/sim/current_loop_sim.hpp"

namespace fs = focrt::sim;
namespace fm = focrt::motor;
namespace ff = focrt::foc;

namespace {

constexpr double kTs = 25e-6;
constexpr double kPi = std::numbers::pi;

fs::CurrentLoopSimConfig<double> standstill() {
  fs::CurrentLoopSimConfig<double> c;
  c.locked_speed_mech_rad_s = 0.0;
  return c;
}

// Mechanical speed at which the back-EMF takes this fraction of the linear voltage limit Vbus/sqrt(3).
double speed_for_emf_fraction(const fs::CurrentLoopSimConfig<double>& c, double fraction) {
  return fraction * c.vbus_V / std::sqrt(3.0) / (c.motor.pole_pairs * c.motor.flux_linkage_Wb);
}

}  // namespace

TEST(CurrentLoopSim, MeasuredBandwidthIsWithinTenPercentOfTheDesign) {
  const auto c = standstill();
  const double bw = fs::measure_q_bandwidth_Hz(c, 5.0, 200.0, 20000.0);
  std::printf("measured -3 dB bandwidth %.1f Hz (designed %.1f Hz)\n", bw, c.bandwidth_Hz);
  EXPECT_NEAR(bw, c.bandwidth_Hz, 0.10 * c.bandwidth_Hz);
}

TEST(CurrentLoopSim, BandwidthHoldsForTheGimbalAndTheSalientMotor) {
  auto c = standstill();
  c.motor = fm::gimbal_4822_class<double>();
  EXPECT_NEAR(fs::measure_q_bandwidth_Hz(c, 3.0, 200.0, 20000.0), 2000.0, 200.0);
  c.motor = fm::ipm_servo_class<double>();
  c.vbus_V = 48.0;
  c.bandwidth_Hz = 1000.0;
  EXPECT_NEAR(fs::measure_q_bandwidth_Hz(c, 3.0, 100.0, 20000.0), 1000.0, 100.0);
}

TEST(CurrentLoopSim, DelayFreeGainDesignMissesTheBandwidthOnTheSampledLoop) {
  // Why the sampled design is used: kp = 2 pi f L ignores the 1.5-period sample/PWM delay, and the
  // delay-induced gain peaking pushes the -3 dB point far above f.
  auto c = standstill();
  c.design = fs::GainDesign::kContinuous;
  EXPECT_GT(fs::measure_q_bandwidth_Hz(c, 5.0, 200.0, 20000.0), 1.5 * c.bandwidth_Hz);
}

TEST(CurrentLoopSim, StepOvershootIsAtMostFivePercentAndRiseTimeMatchesBandwidth) {
  fs::CurrentLoopSim<double> sim(standstill());
  std::vector<double> iq;
  for (int k = 0; k < 40; ++k) {
    sim.step({0.0, 0.0});
    iq.push_back(sim.true_current_dq().q);
  }
  for (int k = 0; k < 800; ++k) {
    sim.step({0.0, 10.0});
    iq.push_back(sim.true_current_dq().q);
  }
  const auto m = fs::step_metrics(iq, 40, 0.0, 10.0, kTs);
  std::printf("step: rise %.1f us, overshoot %.3f %%, settling %.1f us\n", m.rise_time_s * 1e6,
              100.0 * m.overshoot, m.settling_time_s * 1e6);
  EXPECT_LE(m.overshoot, 0.05);
  // A first-order loop of bandwidth f rises 10-90 % in ln(9)/(2 pi f) = 175 us at 2 kHz.
  EXPECT_NEAR(m.rise_time_s, std::log(9.0) / (2.0 * kPi * 2000.0), 0.15 * 175e-6);
  EXPECT_LT(m.steady_state_error, 0.005);
}

TEST(CurrentLoopSim, DecouplingFeedForwardReducesDAxisExcursionOnAQStepAtSpeed) {
  auto excursion = [](bool decoupling) {
    auto c = standstill();
    c.decoupling = decoupling;
    c.locked_speed_mech_rad_s = speed_for_emf_fraction(c, 0.5);
    fs::CurrentLoopSim<double> sim(c);
    for (int k = 0; k < 400; ++k) sim.step({0.0, 0.0});
    double worst = 0.0;
    for (int k = 0; k < 800; ++k) {
      sim.step({0.0, 10.0});
      worst = std::max(worst, std::fabs(sim.true_current_dq().d));
    }
    return worst;
  };
  const double with_ff = excursion(true);
  const double without_ff = excursion(false);
  std::printf("|id| excursion on iq step at speed: with ff %.3f A, without %.3f A\n", with_ff, without_ff);
  // The cross-coupling w*Lq*iq (1.4 V here) is what the d PI must otherwise reject on its own.
  EXPECT_GT(without_ff, 2.5 * with_ff);
  EXPECT_LT(with_ff, 0.1 * 10.0);
}

TEST(CurrentLoopSim, BackCalculationAntiWindupRecoversFromVoltageSaturationWithLessOvershoot) {
  auto overshoot = [](ff::AntiWindup aw, int& saturated_periods) {
    auto c = standstill();
    c.anti_windup = aw;
    c.locked_speed_mech_rad_s = speed_for_emf_fraction(c, 0.8);  // back-EMF leaves little headroom
    fs::CurrentLoopSim<double> sim(c);
    for (int k = 0; k < 400; ++k) sim.step({0.0, 0.0});
    std::vector<double> iq;
    saturated_periods = 0;
    for (int k = 0; k < 1600; ++k) {
      sim.step({0.0, 20.0});
      iq.push_back(sim.true_current_dq().q);
      saturated_periods += sim.last_step().loop.saturated ? 1 : 0;
    }
    EXPECT_NEAR(iq.back(), 20.0, 0.1);  // reachable in steady state: only the transient saturates
    return fs::step_metrics(iq, 0, 0.0, 20.0, kTs).overshoot;
  };
  int sat_none = 0;
  int sat_bc = 0;
  const double os_none = overshoot(ff::AntiWindup::kNone, sat_none);
  const double os_bc = overshoot(ff::AntiWindup::kBackCalculation, sat_bc);
  std::printf("overshoot after saturation: none %.3f, back-calculation %.4f\n", os_none, os_bc);
  ASSERT_GT(sat_none, 5);  // the scenario really saturates
  ASSERT_GT(sat_bc, 5);
  EXPECT_GT(os_none, 0.05);
  EXPECT_LT(os_bc, 0.02);
  EXPECT_LT(os_bc, 0.25 * os_none);
}

TEST(CurrentLoopSim, BackCalculationAntiWindupHelpsAtLowBusToo) {
  auto overshoot = [](ff::AntiWindup aw) {
    auto c = standstill();
    c.anti_windup = aw;
    c.vbus_V = 4.0;  // 30 A needs 1.8 V of the 2.3 V limit: the step saturates for ~1 ms
    fs::CurrentLoopSim<double> sim(c);
    std::vector<double> iq;
    for (int k = 0; k < 4000; ++k) {
      sim.step({0.0, 30.0});
      iq.push_back(sim.true_current_dq().q);
    }
    return fs::step_metrics(iq, 0, 0.0, 30.0, kTs).overshoot;
  };
  const double os_none = overshoot(ff::AntiWindup::kNone);
  const double os_bc = overshoot(ff::AntiWindup::kBackCalculation);
  EXPECT_GT(os_none, 0.10);
  EXPECT_LT(os_bc, 0.02);
}

TEST(CurrentLoopSim, SteadyStateVoltagesMatchTheSeedsDqEquations) {
  auto c = standstill();
  c.locked_speed_mech_rad_s = speed_for_emf_fraction(c, 0.5);
  fs::CurrentLoopSim<double> sim(c);
  for (int k = 0; k < 2000; ++k) sim.step({-3.0, 12.0});
  double vd = 0.0, vq = 0.0, id = 0.0, iq = 0.0;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    sim.step({-3.0, 12.0});
    vd += sim.last_step().loop.v_V.d / n;
    vq += sim.last_step().loop.v_V.q / n;
    id += sim.true_current_dq().d / n;
    iq += sim.true_current_dq().q / n;
  }
  const auto& p = c.motor;
  const double w = p.pole_pairs * *c.locked_speed_mech_rad_s;
  const double r = sim.plant().motor().resistance_ohm();
  const double vd_seed = r * id - w * p.lq_H * iq;
  const double vq_seed = r * iq + w * p.ld_H * id + w * p.flux_linkage_Wb;
  // Budget: the average of a stationary voltage over a period in which the rotor turns w*Ts = 0.12 rad
  // is shorter by sinc(w Ts / 2) = 0.9994, and the boundary currents differ from the period mean by
  // (V w / L) Ts^2 / 12 = 0.07 A, and the encoder's floor quantisation reads the angle half a count
  // (2.1 mrad electrical) late, which rotates V by that much: together well under 1 % of |V| (7 V).
  const double tol = 0.01 * std::hypot(vd_seed, vq_seed);
  std::printf("vd %.4f (seed %.4f)  vq %.4f (seed %.4f)\n", vd, vd_seed, vq, vq_seed);
  EXPECT_NEAR(vd, vd_seed, tol);
  EXPECT_NEAR(vq, vq_seed, tol);
  EXPECT_NEAR(id, -3.0, 0.15);
  EXPECT_NEAR(iq, 12.0, 0.15);
}

TEST(CurrentLoopSim, ElectricalPowerInEqualsMechanicalPowerOutPlusCopperLoss) {
  // Free rotor accelerated against a load by a constant q current: the test sums each power itself.
  auto c = standstill();
  c.locked_speed_mech_rad_s.reset();
  c.load_torque_Nm = 0.05;
  fs::CurrentLoopSim<double> sim(c);
  const auto& p = c.motor;
  auto state = [&]() { return sim.plant().motor().state(); };
  for (int k = 0; k < 200; ++k) sim.step({0.0, 6.0});
  const auto s0 = state();
  double e_in = 0.0, e_cu = 0.0, e_fric = 0.0, e_load = 0.0;
  for (int k = 0; k < 2000; ++k) {  // 50 ms
    const auto a = state();
    const double r = sim.plant().motor().resistance_ohm();
    sim.step({0.0, 6.0});
    const auto b = state();
    const auto& out = sim.plant().last_period();
    e_in += out.bus_current_A * c.vbus_V * kTs;
    e_cu += 0.5 * kTs * 1.5 * r * (a.id_A * a.id_A + a.iq_A * a.iq_A + b.id_A * b.id_A + b.iq_A * b.iq_A);
    auto fric = [&](double w) { return p.viscous_Nms_rad * w * w + p.coulomb_Nm * std::fabs(w); };
    e_fric += 0.5 * kTs * (fric(a.omega_mech_rad_s) + fric(b.omega_mech_rad_s));
    e_load += 0.5 * kTs * c.load_torque_Nm * (a.omega_mech_rad_s + b.omega_mech_rad_s);
  }
  const auto s1 = state();
  ASSERT_GT(s1.omega_mech_rad_s, 50.0);
  const double d_kin =
      0.5 * p.inertia_kgm2 *
      (s1.omega_mech_rad_s * s1.omega_mech_rad_s - s0.omega_mech_rad_s * s0.omega_mech_rad_s);
  const double d_mag = 0.75 * (p.ld_H * (s1.id_A * s1.id_A - s0.id_A * s0.id_A) +
                               p.lq_H * (s1.iq_A * s1.iq_A - s0.iq_A * s0.iq_A));
  const double e_mech = d_kin + e_fric + e_load;
  std::printf("power balance: in %.6f J, out %.6f J, error %.4f %%\n", e_in, e_mech + e_cu + d_mag,
              100.0 * (e_mech + e_cu + d_mag - e_in) / e_in);
  EXPECT_NEAR(e_mech + e_cu + d_mag, e_in, 0.005 * e_in);
}

TEST(CurrentLoopSim, SixStepTorqueRippleIsFarLargerThanFocs) {
  auto c = standstill();
  c.locked_speed_mech_rad_s = 200.0;
  const auto& p = c.motor;
  auto ripple = [](const std::vector<double>& t) {
    double lo = t.front(), hi = t.front(), mean = 0.0;
    for (double x : t) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
      mean += x / static_cast<double>(t.size());
    }
    return (hi - lo) / mean;
  };
  // Two electrical periods at 200 rad/s mech x 11 pole pairs: 2.86 ms each.
  const int window = static_cast<int>(2.0 * 2.0 * kPi / (p.pole_pairs * 200.0) / kTs);
  auto torque = [&](const fm::PmsmState<double>& s) {
    return 1.5 * p.pole_pairs * (p.flux_linkage_Wb * s.iq_A + (p.ld_H - p.lq_H) * s.id_A * s.iq_A);
  };

  fs::CurrentLoopSim<double> foc_sim(c);
  std::vector<double> t_foc;
  for (int k = 0; k < 800 + window; ++k) {
    foc_sim.step({0.0, 10.0});
    if (k >= 800) t_foc.push_back(torque(foc_sim.plant().motor().state()));
  }

  fs::CurrentLoopSim<double> six(c);
  std::vector<double> t_six;
  // Open-loop 120-degree six-step at about the same mean current: line back-EMF plus 2 R i across the pair.
  const double e_ll = std::sqrt(3.0) * p.pole_pairs * p.flux_linkage_Wb * 200.0;
  const double amplitude = (e_ll + 2.0 * p.resistance_ohm * 10.0) / c.vbus_V;
  for (int k = 0; k < 800 + window; ++k) {
    const auto enc = six.plant().sample_encoder();
    const double theta = p.pole_pairs * enc.angle_mech_rad;
    const auto cmd = ff::six_step(theta, amplitude, ff::SixStepMode::kConduction120);
    fm::Inverter<double>::LegMask legs{true, true, true};
    if (cmd.floating_phase >= 0) legs[static_cast<std::size_t>(cmd.floating_phase)] = false;
    six.step_open_loop({cmd.duty.a, cmd.duty.b, cmd.duty.c}, legs);
    if (k >= 800) t_six.push_back(torque(six.plant().motor().state()));
  }
  const double r_foc = ripple(t_foc);
  const double r_six = ripple(t_six);
  std::printf("torque ripple peak-peak / mean: six-step %.3f, FOC %.4f\n", r_six, r_foc);
  ASSERT_GT(t_six.front() + t_six.back(), 0.0);
  // Sinusoidal back-EMF with 120-degree blocks of current: at least 1 - cos(30 deg) = 13 % peak-peak.
  EXPECT_GT(r_six, 0.13);
  EXPECT_LT(r_foc, 0.02);
  EXPECT_GT(r_six, 10.0 * r_foc);
}

TEST(CurrentLoopSim, FloatControllerOnFloatPlantMeetsTheSameSpec) {
  fs::CurrentLoopSimConfig<float> c;
  c.locked_speed_mech_rad_s = 0.0f;
  const float bw = fs::measure_q_bandwidth_Hz(c, 5.0f, 200.0f, 20000.0f);
  EXPECT_NEAR(bw, 2000.0f, 200.0f);
  fs::CurrentLoopSim<float> sim(c);
  std::vector<float> iq;
  for (int k = 0; k < 800; ++k) {
    sim.step({0.0f, 10.0f});
    iq.push_back(sim.true_current_dq().q);
  }
  const auto m = fs::step_metrics(iq, 0, 0.0f, 10.0f, 25e-6f);
  EXPECT_LE(m.overshoot, 0.05f);
  EXPECT_LT(m.steady_state_error, 0.005f);
}

TEST(CurrentLoopSim, MeasurementNoiseDoesNotShiftTheSteadyStateCurrent) {
  // 0.2 A rms ADC noise (about 7 LSB): the loop averages it out; the mean current stays on the reference.
  auto c = standstill();
  c.current_noise_rms_A = 0.2;
  fs::CurrentLoopSim<double> sim(c);
  for (int k = 0; k < 400; ++k) sim.step({0.0, 8.0});
  double mean = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    sim.step({0.0, 8.0});
    mean += sim.true_current_dq().q / n;
  }
  EXPECT_NEAR(mean, 8.0, 0.02);
}
