// focrt-demo: runs libs/foc's FOC step with the firmware's policies (foc_step.hpp: the step the servo's ISR
// runs) on the libs/motor plant (X4114-class motor, 40 kHz, one period of computation delay), prints the
// q-axis step response and the measured closed-loop bandwidth against the design, and exits 0 only if the
// figures meet spec (bandwidth within 10 %, overshoot <= 5 %, steady-state error <= 0.5 %). All logic is in
// tests/sim/harness, shared with the sim tests.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "focrt/sim/current_loop_sim.hpp"

namespace {

struct StepRun {
  focrt::sim::StepMetrics<double> m;
  double id_excursion_A;
};

StepRun run_step(const focrt::sim::CurrentLoopSimConfig<double>& c, double iq_A) {
  focrt::sim::CurrentLoopSim<double> sim(c);
  const int pre = 400;
  std::vector<double> iq;
  for (int k = 0; k < pre; ++k) {
    sim.step({0.0, 0.0});
    iq.push_back(sim.true_current_dq().q);
  }
  double id_max = 0.0;
  for (int k = 0; k < 1600; ++k) {
    sim.step({0.0, iq_A});
    iq.push_back(sim.true_current_dq().q);
    id_max = std::max(id_max, std::fabs(sim.true_current_dq().d));
  }
  return {focrt::sim::step_metrics(iq, pre, 0.0, iq_A, sim.ts_s()), id_max};
}

}  // namespace

int main() {
  using focrt::sim::CurrentLoopSimConfig;
  CurrentLoopSimConfig<double> c;
  c.locked_speed_mech_rad_s = 0.0;
  const auto& p = c.motor;
  std::printf("focrt-demo: closed-loop dq current control on the motor plant\n");
  std::printf("  motor: X4114 class, R %.3f ohm, L %.1f uH, lambda %.3f mWb, %d pole pairs, KV %.0f rpm/V\n",
              p.resistance_ohm, p.lq_H * 1e6, p.flux_linkage_Wb * 1e3, p.pole_pairs,
              focrt::motor::kv_rpm_V(p));
  std::printf(
      "  loop: the firmware's FOC step (foc::isr_foc_step), %.0f kHz PWM, one period computation delay,"
      " bus %.0f V, design bandwidth %.0f Hz\n",
      c.pwm_frequency_Hz / 1e3, c.vbus_V, c.bandwidth_Hz);
  {
    focrt::sim::CurrentLoopSim<double> s(c);
    std::printf("  gains (sampled-loop design): kp %.4f V/A, ki %.1f V/(A s)\n", s.loop().config().kp_q,
                s.loop().config().ki_q);
  }

  const double iq_step = 10.0;
  const StepRun still = run_step(c, iq_step);
  auto c_speed = c;
  c_speed.locked_speed_mech_rad_s = 0.5 * c.vbus_V / std::sqrt(3.0) / (p.pole_pairs * p.flux_linkage_Wb);
  const StepRun moving = run_step(c_speed, iq_step);
  const double bw = focrt::sim::measure_q_bandwidth_Hz(c, 5.0, 200.0, 20000.0);

  // Throughput: one simulated second of closed loop (40,000 periods x 8 RK4 substeps).
  focrt::sim::CurrentLoopSim<double> sim(c);
  const auto t0 = std::chrono::steady_clock::now();
  const int periods = static_cast<int>(c.pwm_frequency_Hz);
  for (int k = 0; k < periods; ++k) sim.step({0.0, (k / 400) % 2 == 0 ? 5.0 : 10.0});
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  auto print_step = [&](const char* name, const StepRun& r) {
    std::printf(
        "  %s q step 0 -> %.0f A: rise (10-90 %%) %.1f us, overshoot %.2f %%, settling (2 %%) %.1f us, "
        "steady-state error %.3f %%, peak |id| %.3f A\n",
        name, iq_step, r.m.rise_time_s * 1e6, r.m.overshoot * 100.0, r.m.settling_time_s * 1e6,
        r.m.steady_state_error * 100.0, r.id_excursion_A);
  };
  print_step("standstill:", still);
  print_step("at 50 % back-EMF:", moving);
  std::printf("  measured -3 dB bandwidth (swept sine, lock-in): %.1f Hz vs designed %.1f Hz (%+.1f %%)\n",
              bw, c.bandwidth_Hz, 100.0 * (bw - c.bandwidth_Hz) / c.bandwidth_Hz);
  std::printf(
      "  simulation speed: %.1f simulated s per wall s (%d PWM periods x %d RK4 substeps in %.3f s)\n",
      1.0 / wall_s, periods, c.substeps, wall_s);

  const bool ok = std::fabs(bw - c.bandwidth_Hz) <= 0.10 * c.bandwidth_Hz && still.m.overshoot <= 0.05 &&
                  moving.m.overshoot <= 0.05 && still.m.steady_state_error <= 0.005 &&
                  moving.m.steady_state_error <= 0.005;
  std::printf("  spec (bandwidth within 10 %%, overshoot <= 5 %%, steady-state error <= 0.5 %%): %s\n",
              ok ? "met" : "NOT MET");
  return ok ? 0 : 1;
}
