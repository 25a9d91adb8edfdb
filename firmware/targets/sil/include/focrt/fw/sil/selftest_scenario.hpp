// The firmware self-test scenario, shared word for word by the Cortex-M4F image (run under QEMU) and the
// host SIL test that compares the two: a current step on a locked rotor, a position step with trajectory
// limits, and an injected encoder loss. It reports named figures through emit(name, value) and a pass/fail
// verdict from physical criteria stated here. It must stay deterministic (no noise, no wall time) so both
// platforms compute the same numbers up to float rounding of their libm.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "focrt/fw/sil/sil_controller.hpp"
#include "focrt/motor/presets.hpp"

namespace focrt::fw::sil {

template <typename T>
struct SelftestResult {
  int failures = 0;
};

// Emit: callable as emit(const char* name, T value). Timer: begin()/end() around each ISR step.
template <typename T, class Emit, class Timer>
SelftestResult<T> run_selftest(Emit&& emit, Timer& timer) {
  SelftestResult<T> r;
  auto check = [&](bool ok) {
    if (!ok) ++r.failures;
    emit("check_ok", ok ? T(1) : T(0));
  };
  const motor::PlantConfig<T> plant = plant_config_for(motor::x4114_class<T>());
  const ServoConfig<T> cfg = servo_config_for(plant);
  SilController<T> sil(plant, cfg);
  check(sil.configured());

  // 1. Current step, rotor locked: 0 → 10 A on q.
  sil.plant().motor().lock_speed(T(0));
  sil.run(8);
  ServoCommand<T> cur;
  cur.mode = Mode::kCurrent;
  cur.i_q_A = T(10);
  cur.watchdog_timeout_s = std::numeric_limits<T>::quiet_NaN();
  sil.command(cur);
  T peak = T(0);
  T iq_at_250us = T(0);
  for (int n = 0; n < 400; ++n) {  // 10 ms
    sil.step_timed(timer);
    const T iq = sil.plant().motor().state().iq_A;
    peak = std::fmax(peak, iq);
    if (n == 9) iq_at_250us = iq;
  }
  const T iq_final = sil.plant().motor().state().iq_A;
  emit("current_iq_at_250us_A", iq_at_250us);
  emit("current_iq_final_A", iq_final);
  emit("current_overshoot_pct", (peak - T(10)) * T(10));
  check(std::fabs(iq_final - T(10)) < T(0.1));
  check(peak <= T(10.5));
  // First-order response of the designed 1 kHz loop after 250 µs: 1 − e^(−2π·1000·(250 − 37.5)e−6) ≈ 0.74.
  check(iq_at_250us > T(6) && iq_at_250us < T(9));

  // 2. Position step, free rotor: 0 → 0.5 rev at ≤ 3 rev/s, ≤ 30 rev/s².
  ServoCommand<T> stop;
  sil.command(stop);
  sil.run(8);
  sil.plant().motor().unlock_speed();
  const T p0 = sil.true_position_rev();
  ServoCommand<T> pos;
  pos.mode = Mode::kPosition;
  pos.position_rev = p0 + T(0.5);
  pos.velocity_limit_rev_s = T(3);
  pos.accel_limit_rev_s2 = T(30);
  pos.watchdog_timeout_s = std::numeric_limits<T>::quiet_NaN();
  sil.command(pos);
  T vmax = T(0);
  for (int n = 0; n < 16000; ++n) {  // 0.4 s; ideal move 0.1 s ramp + 0.067 s cruise + 0.1 s ramp
    sil.step_timed(timer);
    vmax = std::fmax(vmax, std::fabs(sil.true_velocity_rev_s()));
  }
  const T err = sil.true_position_rev() - (p0 + T(0.5));
  emit("position_error_rev", err);
  emit("position_max_velocity_rev_s", vmax);
  emit("position_reported_rev", sil.status().position_rev - p0);
  check(std::fabs(err) < T(0.002));
  check(vmax <= T(3) * T(1.05));
  check(sil.status().trajectory_complete);

  // 3. Encoder loss while holding position: gates off within 1 ms, fault 35, latched.
  sil.plant().encoder().lose_signal(true);
  int periods_to_off = -1;
  for (int n = 0; n < 400; ++n) {
    sil.step_timed(timer);
    if (periods_to_off < 0 && sil.hal().applied_gates() == Gates::kOff) periods_to_off = n + 1;
  }
  const auto s = sil.status();
  emit("fault_code", T(static_cast<int>(s.fault)));
  emit("fault_periods_to_gates_off", T(periods_to_off));
  check(s.fault == Fault::kEncoder && s.mode == Mode::kFault);
  check(periods_to_off > 0 && periods_to_off <= 40);
  emit("failures", T(r.failures));
  return r;
}

}  // namespace focrt::fw::sil
