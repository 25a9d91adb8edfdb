// One complete FOC current-control step, the part of the ISR between the ADC and the timer compare
// registers: Clarke of two measured phase currents, Park, the dq CurrentLoop (2 PI + decoupling + voltage
// limit), inverse Park at the delay-compensated angle, SVPWM. Hardware-free so the firmware, the SIL
// plant tests and the benchmark run the same code. It must never be called with a stale angle: the angle
// passed is the one sampled with the currents.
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
struct FocStepConfig {
  Overmodulation overmodulation = Overmodulation::kClampHexagon;
  T angle_delay_periods{T(1.5)};  // see delay_compensated_angle_rad(); 0 disables
  TrigMode trig = TrigMode::kFast;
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

template <typename T>
struct FocStepOutput {
  SvpwmResult<T> pwm{};
  Dq<T> i_meas_A{};
  CurrentLoopOutput<T> loop{};
  AlphaBeta<T> v_alpha_beta_V{};
};

namespace detail {
template <typename T>
[[nodiscard]] inline SinCos<T> sin_cos(T theta_rad, TrigMode mode) {
  if (mode == TrigMode::kFast) return fast_sin_cos(theta_rad);
  return {std::sin(theta_rad), std::cos(theta_rad)};
}
}  // namespace detail

// RT: one PWM period.
template <typename T>
[[nodiscard]] inline FocStepOutput<T> isr_foc_step(CurrentLoop<T>& loop, const FocStepInput<T>& in,
                                                   const FocStepConfig<T>& config = {}) {
  FocStepOutput<T> out;
  const SinCos<T> sc = detail::sin_cos(in.theta_rad, config.trig);
  out.i_meas_A = park(clarke(in.i_a_A, in.i_b_A), sc.sin, sc.cos);
  out.loop = loop.isr_update(in.i_ref_A, out.i_meas_A, in.omega_rad_s, in.vbus_V);
  const T theta_pwm = delay_compensated_angle_rad(in.theta_rad, in.omega_rad_s, loop.config().ts_s,
                                                  config.angle_delay_periods);
  const SinCos<T> sc_pwm = config.angle_delay_periods != T(0) ? detail::sin_cos(theta_pwm, config.trig) : sc;
  out.v_alpha_beta_V = inverse_park(out.loop.v_V, sc_pwm.sin, sc_pwm.cos);
  out.pwm = svpwm_min_max(out.v_alpha_beta_V, in.vbus_V, config.overmodulation);
  return out;
}

}  // namespace focrt::foc
