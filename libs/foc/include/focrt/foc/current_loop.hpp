// The dq current controller run once per PWM period: a PI per axis, decoupling feed-forward from the dq
// machine model, a voltage limit |V| <= ratio * Vbus/sqrt(3) with d-axis priority, and anti-windup tied to
// that limit. It knows no hardware and no angle: foc_step.hpp does Clarke/Park before it and inverse
// Park/SVPWM after. It must never output a voltage vector longer than the limit, and never
// allocate or block.
//
// Feed-forward uses the measured currents:  v_d = PI_d - w*Lq*iq,  v_q = PI_q + w*Ld*id + w*lambda
// (docs/conventions.md dq model). Limit: Vd is clamped to +-Vmax first, then Vq to +-sqrt(Vmax^2 - Vd^2).
// The clamp is applied inside each axis' PI (limits moved every step), so back-calculation sees the value
// actually applied.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include "focrt/foc/constants.hpp"
#include "focrt/foc/pi.hpp"
#include "focrt/foc/pi_design.hpp"
#include "focrt/foc/transforms.hpp"

namespace focrt::foc {

template <typename T>
struct CurrentLoopConfig {
  T kp_d{};  // V/A
  T ki_d{};  // V/(A s)
  T kp_q{};
  T ki_q{};
  T ld_H{};
  T lq_H{};
  T flux_linkage_Wb{};
  T ts_s{};
  bool decoupling = true;
  T max_voltage_ratio{T(1)};  // fraction of the linear SVPWM limit Vbus/sqrt(3)
  AntiWindup anti_windup = AntiWindup::kBackCalculation;
  T kaw_1_s{};  // back-calculation gain; 0 selects default_kaw(kp, ki) per axis
};

template <typename T>
struct CurrentLoopOutput {
  Dq<T> v_V{};
  bool saturated = false;  // either axis on its limit this step
  T v_limit_V{};           // ratio * Vbus/sqrt(3) used this step
};

// Gains from bandwidth (kp = 2 pi f L, ki = 2 pi f R) per axis; empty for an invalid plant.
template <typename T>
[[nodiscard]] inline std::optional<CurrentLoopConfig<T>> current_loop_config_from_bandwidth(
    T resistance_ohm, T ld_H, T lq_H, T flux_linkage_Wb, T ts_s, T bandwidth_Hz) {
  const auto d = current_pi_gains_from_bandwidth(ld_H, resistance_ohm, bandwidth_Hz);
  const auto q = current_pi_gains_from_bandwidth(lq_H, resistance_ohm, bandwidth_Hz);
  if (!d || !q || !(ts_s > T(0))) return std::nullopt;
  CurrentLoopConfig<T> c;
  c.kp_d = d->kp;
  c.ki_d = d->ki;
  c.kp_q = q->kp;
  c.ki_q = q->ki;
  c.ld_H = ld_H;
  c.lq_H = lq_H;
  c.flux_linkage_Wb = flux_linkage_Wb;
  c.ts_s = ts_s;
  return c;
}

// Angle for the inverse Park of a voltage computed from currents sampled now. The voltage is latched at
// the next PWM update and acts, on average, over the period after that: its centre lies 1.5 periods after
// the sample, so the rotor has turned omega*1.5*Ts by then. Pass delay_periods = 0 to disable.
template <typename T>
[[nodiscard]] inline T delay_compensated_angle_rad(T theta_rad, T omega_rad_s, T ts_s,
                                                   T delay_periods = T(1.5)) {
  return theta_rad + omega_rad_s * ts_s * delay_periods;
}

template <typename T>
class CurrentLoop {
 public:
  CurrentLoop() = default;
  explicit CurrentLoop(const CurrentLoopConfig<T>& config) { configure(config); }

  void configure(const CurrentLoopConfig<T>& config) {
    config_ = config;
    pi_d_.configure(axis_config(config.kp_d, config.ki_d));
    pi_q_.configure(axis_config(config.kp_q, config.ki_q));
    vmax_per_vbus_ = std::max(config.max_voltage_ratio, T(0)) * kInvSqrt3<T>;
    ff_ld_ = config.decoupling ? config.ld_H : T(0);
    ff_lq_ = config.decoupling ? config.lq_H : T(0);
    ff_flux_ = config.decoupling ? config.flux_linkage_Wb : T(0);
    back_calculation_ = config.anti_windup == AntiWindup::kBackCalculation;
    reset();
  }
  [[nodiscard]] const CurrentLoopConfig<T>& config() const { return config_; }

  // RT: one PWM period. Currents in A (amplitude-invariant dq, peak phase), omega electrical, vbus in V.
  // The common case (back-calculation, every input finite, a bus >= 0) is one test and the straight
  // arithmetic; anything else takes isr_update_checked(), which gives the same result where both apply.
  CurrentLoopOutput<T> isr_update(Dq<T> i_ref_A, Dq<T> i_meas_A, T omega_e_rad_s, T vbus_V) {
    const T e_d = i_ref_A.d - i_meas_A.d;
    const T e_q = i_ref_A.q - i_meas_A.q;
    // Decoupling off leaves these coefficients zero (configure()).
    const T ff_d = -omega_e_rad_s * (ff_lq_ * i_meas_A.q);
    const T ff_q = omega_e_rad_s * (ff_ld_ * i_meas_A.d + ff_flux_);
    const T vmax = vmax_per_vbus_ * vbus_V;
    // A sum is finite only if every term is (an overflow merely takes the checked path).
    // Both paths end in scalars and one result built from them, so the caller keeps it in registers.
    T vd;
    T vq;
    T v_limit;
    bool saturated;
    if (!back_calculation_ || !(vmax >= T(0)) || !std::isfinite(e_d + e_q + ff_d + ff_q + vmax)) {
      update_checked(i_ref_A, i_meas_A, omega_e_rad_s, vbus_V);
      vd = checked_out_.v_V.d;
      vq = checked_out_.v_V.q;
      v_limit = checked_out_.v_limit_V;
      saturated = checked_out_.saturated;
    } else {
      bool sat_d = false;
      bool sat_q = false;
      vd = pi_d_.isr_update_back_calculation(e_d, ff_d, vmax, sat_d);
      const T room = vmax * vmax - vd * vd;
      const T vq_max = std::sqrt(room > T(0) ? room : T(0));
      vq = pi_q_.isr_update_back_calculation(e_q, ff_q, vq_max, sat_q);
      v_limit = vmax;
      saturated = sat_d || sat_q;
    }
    return CurrentLoopOutput<T>{{vd, vq}, saturated, v_limit};
  }

  // RT: the same step for any input: a NaN or infinite bus counts as 0 V, a non-finite speed drops the
  // feed-forward, and each PI guards its own error and feed-forward (pi.hpp); every anti-windup mode.
  CurrentLoopOutput<T> isr_update_checked(Dq<T> i_ref_A, Dq<T> i_meas_A, T omega_e_rad_s, T vbus_V) {
    update_checked(i_ref_A, i_meas_A, omega_e_rad_s, vbus_V);
    return checked_out_;
  }

  void reset() {
    pi_d_.reset();
    pi_q_.reset();
  }

  // Pre-load the integrators (bumpless transfer, e.g. from voltage mode): the PI outputs are
  // integrator + kp*e, so this sets the voltage the loop starts from with zero error, less feed-forward.
  void reset(Dq<T> integrator_V) {
    pi_d_.reset(integrator_V.d);
    pi_q_.reset(integrator_V.q);
  }

  [[nodiscard]] const Pi<T>& pi_d() const { return pi_d_; }
  [[nodiscard]] const Pi<T>& pi_q() const { return pi_q_; }

 private:
  // The checked step, its result left in checked_out_.
  [[gnu::noinline]] void update_checked(Dq<T> i_ref_A, Dq<T> i_meas_A, T omega_e_rad_s, T vbus_V) {
    const T vbus = std::isfinite(vbus_V) ? std::max(vbus_V, T(0)) : T(0);
    const T vmax = vmax_per_vbus_ * vbus;
    checked_out_.v_limit_V = vmax;
    T ff_d = T(0);
    T ff_q = T(0);
    if (std::isfinite(omega_e_rad_s)) {
      ff_d = -omega_e_rad_s * (ff_lq_ * i_meas_A.q);
      ff_q = omega_e_rad_s * (ff_ld_ * i_meas_A.d + ff_flux_);
    }
    const T vd = pi_d_.isr_update(i_ref_A.d - i_meas_A.d, ff_d, -vmax, vmax);
    const T vq_max = std::sqrt(std::max(vmax * vmax - vd * vd, T(0)));
    const T vq = pi_q_.isr_update(i_ref_A.q - i_meas_A.q, ff_q, -vq_max, vq_max);
    checked_out_.v_V = {vd, vq};
    checked_out_.saturated = pi_d_.saturated() || pi_q_.saturated();
  }

  PiConfig<T> axis_config(T kp, T ki) const {
    PiConfig<T> c;
    c.kp = kp;
    c.ki = ki;
    c.ts_s = config_.ts_s;
    c.out_min = T(0);
    c.out_max = T(0);
    c.anti_windup = config_.anti_windup;
    c.kaw_1_s = config_.kaw_1_s > T(0) ? config_.kaw_1_s : default_kaw(kp, ki);
    return c;
  }

  CurrentLoopConfig<T> config_{};
  Pi<T> pi_d_{};
  Pi<T> pi_q_{};
  // From the configuration, so the step only multiplies.
  T vmax_per_vbus_{};  // max(ratio, 0) / sqrt(3)
  T ff_ld_{};          // decoupling coefficients, zero with decoupling off
  T ff_lq_{};
  T ff_flux_{};
  bool back_calculation_ = true;
  CurrentLoopOutput<T> checked_out_{};  // update_checked()'s result
};

}  // namespace focrt::foc
