// One FOC current-control step, the part of the ISR between the ADC and the timer compare registers:
// Clarke of two measured phase currents and Park (isr_foc_measure), the dq CurrentLoop (2 PI + decoupling
// + voltage limit), the rotor's advance over the computation delay, inverse Park and the modulator
// (isr_foc_output). The firmware's servo (firmware/app servo.hpp) runs these functions in its ISR with the
// default policies, and so do the SIL plant tests, the current-loop sim harness, focrt-demo and bench_foc;
// the other policies are for comparison. Hardware-free and allocation-free. It must never be called with a
// stale angle: the angle passed is the one sampled with the currents.
//
// Three entry points, for three callers:
//   isr_foc_step(loop, FocStepInput, cfg)        phase currents + angle in, duties out (the whole step);
//   isr_foc_current_step(loop, angle, i_dq, ...)  after Park (the servo measures once per period in every
//                                                 mode and runs the loop only in the current-driven ones);
//   isr_foc_output(v_dq, angle, vbus, cfg)        a dq voltage to duties (the servo's voltage mode).
//
// Policies (template parameters of FocStepConfig):
//   Modulator  SvpwmDutiesModulator (default): min/max SVPWM duties only; SvpwmMinMaxModulator: the same
//              duties plus sector and on-times (svpwm_min_max), with a choice of overmodulation.
//   Delay      RotateDelay (default): the sampled sin/cos rotated by the advance with a short series;
//              RecomputeDelay: sin/cos of the advanced angle evaluated again (fast_sin_cos or libm).
#pragma once

#include <cmath>

#include "focrt/foc/current_loop.hpp"
#include "focrt/foc/fast_trig.hpp"
#include "focrt/foc/svpwm.hpp"
#include "focrt/foc/transforms.hpp"

namespace focrt::foc {

enum class TrigMode {
  kStd,   // std::sin / std::cos
  kFast,  // fast_sin_cos (|error| <= 1e-6)
};

template <typename T>
[[nodiscard]] inline SinCos<T> sin_cos(T theta_rad, TrigMode mode) {
  if (mode == TrigMode::kFast) return fast_sin_cos(theta_rad);
  return {std::sin(theta_rad), std::cos(theta_rad)};
}

// The electrical angle the step works at: theta and its sin/cos (computed once per period), and the
// electrical speed that the delay compensation advances it by.
template <typename T>
struct FocAngle {
  T theta_rad{};
  SinCos<T> sc{T(0), T(1)};
  T omega_rad_s{};
};

// Delay policy: rotate the sampled (sin, cos) by the advance delta with sin d = d - d^3/6 and
// cos d = 1 - d^2/2 + d^4/24. |error| <= |d|^5/120: 2e-8 at d = 0.1 rad (an 11-pole-pair motor at
// 40 rev/s, 40 kHz, 1.5 periods) and 3e-4 at 0.5 rad (180 rev/s). No trig call.
template <typename T>
struct RotateDelay {
  [[nodiscard]] SinCos<T> advance(const FocAngle<T>& a, T delta_rad) const {
    const T d2 = delta_rad * delta_rad;
    const T sd = delta_rad * (T(1) - d2 * (T(1) / T(6)));
    const T cd = T(1) - d2 * (T(0.5) - d2 * (T(1) / T(24)));
    return {a.sc.sin * cd + a.sc.cos * sd, a.sc.cos * cd - a.sc.sin * sd};
  }
};

// Delay policy: sin/cos of theta + delta evaluated again (exact to the trig's own error at any speed).
template <typename T>
struct RecomputeDelay {
  TrigMode trig = TrigMode::kFast;
  [[nodiscard]] SinCos<T> advance(const FocAngle<T>& a, T delta_rad) const {
    return sin_cos(a.theta_rad + delta_rad, trig);
  }
};

// Modulator policy: the three duties (svpwm_duties), a vector outside the hexagon scaled onto it.
template <typename T>
struct SvpwmDutiesModulator {
  using Result = SvpwmDuties<T>;
  [[nodiscard]] Result modulate(const AlphaBeta<T>& v, T vbus_V) const { return svpwm_duties(v, vbus_V); }
};

// Modulator policy: svpwm_min_max (the same duties inside the hexagon, plus sector and on-times).
template <typename T>
struct SvpwmMinMaxModulator {
  using Result = SvpwmResult<T>;
  Overmodulation overmodulation = Overmodulation::kClampHexagon;
  [[nodiscard]] Result modulate(const AlphaBeta<T>& v, T vbus_V) const {
    return svpwm_min_max(v, vbus_V, overmodulation);
  }
};

template <typename T, class Modulator = SvpwmDutiesModulator<T>, class Delay = RotateDelay<T>>
struct FocStepConfig {
  // The inverse Park uses theta + omega * angle_delay_periods * Ts (delay_compensated_angle_rad): the
  // voltage computed from currents sampled now is latched at the next PWM update and acts, on average,
  // over the period after that, whose centre lies 1.5 periods after the sample. 0 disables the advance.
  T angle_delay_periods{T(1.5)};
  TrigMode trig = TrigMode::kFast;  // isr_foc_step's own sin/cos of theta
  Modulator modulator{};
  Delay delay{};
};

template <typename T>
struct FocStepInput {
  T i_a_A{};  // measured phase currents (c = -a - b)
  T i_b_A{};
  T theta_rad{};    // electrical angle at the current sample
  T omega_rad_s{};  // electrical speed
  T vbus_V{};
  Dq<T> i_ref_A{};
};

template <typename T, class Modulator = SvpwmDutiesModulator<T>>
struct FocStepOutput {
  typename Modulator::Result pwm{};  // .duty (and .saturated) for every modulator
  Dq<T> i_meas_A{};
  CurrentLoopOutput<T> loop{};
  AlphaBeta<T> v_alpha_beta_V{};
};

// The stationary-frame voltage and the modulator's result of isr_foc_output().
template <typename T, class Modulator>
struct FocOutput {
  AlphaBeta<T> v_alpha_beta_V{};
  typename Modulator::Result pwm{};
};

// RT: Clarke of two phase currents (c = -a - b) and Park at the sampled angle.
template <typename T>
[[nodiscard, gnu::always_inline]] inline Dq<T> isr_foc_measure(T i_a_A, T i_b_A, const SinCos<T>& sc) {
  return park(clarke(i_a_A, i_b_A), sc.sin, sc.cos);
}

// RT: a dq voltage to duties: inverse Park at the delay-compensated angle (ts_s the PWM period), then the
// modulator.
template <typename T, class M, class D>
[[nodiscard, gnu::always_inline]] inline FocOutput<T, M> isr_foc_output(const Dq<T>& v_V,
                                                                        const FocAngle<T>& angle, T vbus_V,
                                                                        T ts_s,
                                                                        const FocStepConfig<T, M, D>& cfg) {
  FocOutput<T, M> out;
  const SinCos<T> sc = cfg.angle_delay_periods != T(0)
                           ? cfg.delay.advance(angle, angle.omega_rad_s * ts_s * cfg.angle_delay_periods)
                           : angle.sc;
  out.v_alpha_beta_V = inverse_park(v_V, sc.sin, sc.cos);
  out.pwm = cfg.modulator.modulate(out.v_alpha_beta_V, vbus_V);
  return out;
}

// RT: the step after Park: the current loop, then isr_foc_output().
template <typename T, class M, class D>
[[nodiscard, gnu::always_inline]] inline FocStepOutput<T, M> isr_foc_current_step(
    CurrentLoop<T>& loop, const FocAngle<T>& angle, const Dq<T>& i_meas_A, const Dq<T>& i_ref_A, T vbus_V,
    const FocStepConfig<T, M, D>& cfg) {
  FocStepOutput<T, M> out;
  out.i_meas_A = i_meas_A;
  const CurrentLoopOutput<T> l = loop.isr_update(i_ref_A, i_meas_A, angle.omega_rad_s, vbus_V);
  // Field by field: a whole-struct copy (it has a bool among floats) would go through memory.
  out.loop.v_V = l.v_V;
  out.loop.saturated = l.saturated;
  out.loop.v_limit_V = l.v_limit_V;
  const FocOutput<T, M> o = isr_foc_output(l.v_V, angle, vbus_V, loop.config().ts_s, cfg);
  out.v_alpha_beta_V = o.v_alpha_beta_V;
  out.pwm = o.pwm;
  return out;
}

// RT: one PWM period from the phase currents and the angle sampled with them.
template <typename T, class M, class D>
[[nodiscard]] inline FocStepOutput<T, M> isr_foc_step(CurrentLoop<T>& loop, const FocStepInput<T>& in,
                                                      const FocStepConfig<T, M, D>& cfg) {
  const FocAngle<T> angle{in.theta_rad, sin_cos(in.theta_rad, cfg.trig), in.omega_rad_s};
  return isr_foc_current_step(loop, angle, isr_foc_measure(in.i_a_A, in.i_b_A, angle.sc), in.i_ref_A,
                              in.vbus_V, cfg);
}

// RT: the same with the default (the firmware's) policies.
template <typename T>
[[nodiscard]] inline FocStepOutput<T> isr_foc_step(CurrentLoop<T>& loop, const FocStepInput<T>& in) {
  return isr_foc_step(loop, in, FocStepConfig<T>{});
}

}  // namespace focrt::foc
