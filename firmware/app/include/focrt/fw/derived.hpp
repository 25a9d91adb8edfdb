// Values derived from the configuration once, in the main loop, so the ISR only multiplies: the
// current-loop gains (from servo.current_bw_hz when servo.pid_dq.* are NaN), the torque constant and its
// inverse, period, thresholds in the units the ISR compares against, the PLL, field-weakening and FOC-step
// settings.
// derive() also rejects configurations that are in range field by field but inconsistent together. It
// must never be called from the ISR.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>

#include "focrt/control/position_law.hpp"
#include "focrt/foc/current_loop.hpp"
#include "focrt/foc/field_weakening.hpp"
#include "focrt/foc/foc_step.hpp"
#include "focrt/foc/motor_constants.hpp"
#include "focrt/foc/pi_design.hpp"
#include "focrt/fw/config.hpp"
#include "focrt/fw/modes.hpp"

namespace focrt::fw {

// Whole PWM periods between sampling the currents and the voltage they produced taking effect: the duties
// computed from the sample at the start of period k are latched at the next update event (period k+1).
inline constexpr int kLoopDelayPeriods = 1;

template <typename T>
struct DerivedParams {
  T ts_s = T(0);
  T current_crossover_Hz = T(0);  // open-loop crossover the PI gains were designed for
  T pwm_rate_Hz = T(0);
  foc::CurrentLoopConfig<T> current_loop{};
  foc::FieldWeakeningConfig<T> field_weakening{};
  control::PositionGains<T> position_gains{};
  // motor.poles > 0 (0: not configured) and R, L, Kv, encoder cpr usable: the servo refuses a driving
  // mode otherwise (fault 36), and nothing below that depends on them is derived.
  bool motor_configured = false;
  int pole_pairs = 1;
  T pole_pairs_signed = T(1);  // pole pairs, negative with motor.invert: electrical turns per encoder turn
  T flux_linkage_Wb = T(0);
  T kt_Nm_A = T(0);
  T inv_kt_A_Nm = T(0);
  T rev_s_to_rad_s_e = T(0);  // 2π·p
  bool invert = false;
  T encoder_offset_rev = T(0);
  std::uint32_t encoder_cpr = 1;
  T encoder_pll_filter_Hz = T(0);
  T jump_threshold_rev = T(0);
  T trip_A = T(0);
  T max_voltage_V = T(0);
  T min_voltage_V = T(0);
  T derate_temperature_C = T(0);
  T fault_temperature_C = T(0);
  T max_velocity_rev_s = T(0);
  T default_velocity_limit_rev_s = T(0);
  T default_accel_limit_rev_s2 = T(0);
  T default_timeout_s = T(0);
  TimeoutBehaviour timeout_behaviour = TimeoutBehaviour::kDamping;
  T flux_brake_min_voltage_V = T(0);
  T inv_flux_brake_resistance_S = T(0);
  foc::FocStepConfig<T> foc_step{};  // the libs/foc step's policies and its delay compensation
};

template <typename T>
constexpr bool motor_constant_usable(T v) {
  return std::isfinite(v) && v > T(0);
}

// Not RT. Empty when the configuration is inconsistent (or a field is out of range).
template <typename T>
[[nodiscard]] std::optional<DerivedParams<T>> derive(const ServoConfig<T>& c) {
  if (!config_in_range(c)) return std::nullopt;
  if (c.motor_poles % 2 != 0) return std::nullopt;
  if (!(c.fault_temperature_C > c.derate_temperature_C)) return std::nullopt;
  if (!(c.max_voltage_V > c.min_voltage_V)) return std::nullopt;
  if (!(c.peak_current_A >= c.max_current_A)) return std::nullopt;
  DerivedParams<T> d;
  d.pwm_rate_Hz = c.pwm_rate_Hz;
  d.ts_s = T(1) / c.pwm_rate_Hz;
  d.pole_pairs = c.motor_poles / 2;
  d.pole_pairs_signed = c.motor_invert ? -T(d.pole_pairs) : T(d.pole_pairs);
  d.motor_configured = d.pole_pairs > 0 && motor_constant_usable(c.motor_resistance_ohm) &&
                       motor_constant_usable(c.motor_inductance_H) &&
                       motor_constant_usable(c.motor_kv_rpm_V) && c.encoder_cpr > 0;
  if (d.motor_configured) {
    d.flux_linkage_Wb = foc::flux_linkage_from_kv(c.motor_kv_rpm_V, d.pole_pairs);
    d.kt_Nm_A = foc::torque_constant_Nm_A(d.pole_pairs, d.flux_linkage_Wb);
    d.inv_kt_A_Nm = T(1) / d.kt_Nm_A;
    d.rev_s_to_rad_s_e = T(2) * foc::kPi<T> * T(d.pole_pairs);
    // Gains for the SAMPLED loop as the ISR runs it (zero-order hold, one period between sampling and the
    // voltage taking effect): the -3 dB bandwidth is then the configured one. The continuous-time formula
    // kp = 2π·bw·L would measure ≈ 1.4·bw at the defaults, 1 kHz at 40 kHz
    // (CurrentGainFigures tests; docs/seed-discrepancies.md).
    const auto g = foc::current_pi_gains_for_sampled_bandwidth(c.motor_inductance_H, c.motor_resistance_ohm,
                                                               c.current_bw_Hz, d.ts_s, kLoopDelayPeriods);
    if (!g) return std::nullopt;
    d.current_crossover_Hz = foc::current_loop_bandwidth_Hz(g->kp, c.motor_inductance_H);
    auto cl = foc::current_loop_config_from_bandwidth(c.motor_resistance_ohm, c.motor_inductance_H,
                                                      c.motor_inductance_H, d.flux_linkage_Wb, d.ts_s,
                                                      d.current_crossover_Hz);
    if (!cl) return std::nullopt;
    if (!std::isnan(c.pid_dq_kp_V_A)) cl->kp_d = cl->kp_q = c.pid_dq_kp_V_A;
    if (!std::isnan(c.pid_dq_ki_V_A_s)) cl->ki_d = cl->ki_q = c.pid_dq_ki_V_A_s;
    cl->max_voltage_ratio = c.max_voltage_ratio;
    d.current_loop = *cl;
  }
  d.field_weakening.enabled = c.field_weakening_enable;
  d.field_weakening.voltage_threshold_ratio = c.field_weakening_threshold;
  d.field_weakening.gain_A_s = c.field_weakening_gain_A_s;
  d.field_weakening.max_negative_id_A = c.field_weakening_max_id_A;
  d.field_weakening.max_current_A = c.peak_current_A;
  d.field_weakening.ts_s = d.ts_s;
  d.position_gains = {c.pid_position_kp_Nm_rev, c.pid_position_ki_Nm_rev_s, c.pid_position_kd_Nm_s_rev,
                      c.pid_position_ilimit_Nm};
  d.invert = c.motor_invert;
  d.encoder_offset_rev = c.encoder_offset_rev;
  d.encoder_cpr = c.encoder_cpr;
  d.encoder_pll_filter_Hz = c.encoder_pll_filter_Hz;
  // Farther than twice the fastest real motion in one period, plus 8 counts of quantisation and PLL slack.
  d.jump_threshold_rev = T(2) * c.encoder_max_speed_rev_s * d.ts_s + T(8) / T(c.encoder_cpr);
  d.trip_A = c.overcurrent_trip_ratio * c.peak_current_A;
  d.max_voltage_V = c.max_voltage_V;
  d.min_voltage_V = c.min_voltage_V;
  d.derate_temperature_C = c.derate_temperature_C;
  d.fault_temperature_C = c.fault_temperature_C;
  d.max_velocity_rev_s = c.max_velocity_rev_s;
  const T inf = std::numeric_limits<T>::infinity();
  d.default_velocity_limit_rev_s =
      std::isnan(c.default_velocity_limit_rev_s) ? inf : c.default_velocity_limit_rev_s;
  d.default_accel_limit_rev_s2 =
      std::isnan(c.default_accel_limit_rev_s2) ? inf : c.default_accel_limit_rev_s2;
  d.default_timeout_s = c.default_timeout_s;
  d.timeout_behaviour = c.timeout_mode == 0 ? TimeoutBehaviour::kFreewheel : TimeoutBehaviour::kDamping;
  d.flux_brake_min_voltage_V = c.flux_brake_min_voltage_V;
  d.inv_flux_brake_resistance_S = T(1) / c.flux_brake_resistance_ohm;
  d.foc_step.angle_delay_periods = c.delay_comp_periods;
  return d;
}

}  // namespace focrt::fw
