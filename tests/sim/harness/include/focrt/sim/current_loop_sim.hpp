// Closed-loop current control of one simulated motor, as the firmware's ISR runs it: at each PWM period
// boundary sample the phase-current ADC and the encoder, run libs/foc's FOC step with the firmware's
// policies (Clarke, Park, dq CurrentLoop, inverse Park at the delay-compensated angle, duties-only SVPWM;
// foc_step.hpp), and latch the duties for the NEXT
// period, while the plant runs the period with the duties computed one period earlier (the one-period
// computation delay of a real MCU). Plus the measurements the sim tests and focrt-demo report: step
// metrics and the closed-loop frequency response by lock-in detection. Host-only test/demo harness: it
// never decides pass/fail itself and never reaches into the controller's internals.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <optional>
#include <vector>

#include "focrt/foc/current_loop.hpp"
#include "focrt/foc/foc_step.hpp"
#include "focrt/foc/pi_design.hpp"
#include "focrt/foc/svpwm.hpp"
#include "focrt/motor/plant.hpp"
#include "focrt/motor/presets.hpp"

namespace focrt::sim {

enum class GainDesign {
  kContinuous,  // kp = 2 pi f L, ki = 2 pi f R (delay ignored)
  kSampled,     // -3 dB of the sampled loop with one period of delay placed at f (pi_design.hpp)
};

template <typename T = double>
struct CurrentLoopSimConfig {
  motor::MotorParams<T> motor = motor::x4114_class<T>();
  T pwm_frequency_Hz{T(40000)};
  int substeps{8};
  T vbus_V{T(24)};
  T bandwidth_Hz{T(2000)};
  GainDesign design{GainDesign::kSampled};
  bool decoupling{true};
  foc::AntiWindup anti_windup{foc::AntiWindup::kBackCalculation};
  T angle_delay_periods{T(1.5)};
  std::optional<T> locked_speed_mech_rad_s{};  // dynamometer; empty: free rotor
  T load_torque_Nm{T(0)};
  T current_full_scale_A{T(60)};
  T current_noise_rms_A{T(0)};
  std::uint32_t encoder_counts_per_rev{1u << 14};
  T dead_time_s{T(0)};
  T speed_pll_bandwidth_Hz{T(300)};
};

template <typename T = double>
class CurrentLoopSim {
 public:
  explicit CurrentLoopSim(const CurrentLoopSimConfig<T>& c) : cfg_(c), plant_(plant_config(c)) {
    const T ts = T(1) / c.pwm_frequency_Hz;
    const auto& m = c.motor;
    auto lc = foc::current_loop_config_from_bandwidth(m.resistance_ohm, m.ld_H, m.lq_H, m.flux_linkage_Wb, ts,
                                                      c.bandwidth_Hz);
    if (lc && c.design == GainDesign::kSampled) {
      const auto gd =
          foc::current_pi_gains_for_sampled_bandwidth(m.ld_H, m.resistance_ohm, c.bandwidth_Hz, ts, 1);
      const auto gq =
          foc::current_pi_gains_for_sampled_bandwidth(m.lq_H, m.resistance_ohm, c.bandwidth_Hz, ts, 1);
      if (gd && gq) {
        lc->kp_d = gd->kp;
        lc->ki_d = gd->ki;
        lc->kp_q = gq->kp;
        lc->ki_q = gq->ki;
      } else {
        lc.reset();
      }
    }
    valid_ = lc.has_value();
    if (lc) {
      lc->decoupling = c.decoupling;
      lc->anti_windup = c.anti_windup;
      loop_.configure(*lc);
    }
    step_cfg_.angle_delay_periods = c.angle_delay_periods;
    if (c.locked_speed_mech_rad_s) plant_.motor().lock_speed(*c.locked_speed_mech_rad_s);
    // The speed observer starts at the rotor's speed, as it would after running for a while.
    speed_est_mech_rad_s_ = plant_.motor().state().omega_mech_rad_s;
    theta_est_mech_rad_ = plant_.motor().state().theta_mech_rad;
  }

  bool valid() const { return valid_; }
  T ts_s() const { return T(1) / cfg_.pwm_frequency_Hz; }

  // One PWM period with this current reference (dq, amperes).
  void step(foc::Dq<T> i_ref_A) {
    // Boundary t_k: sample, then compute the duties that will be latched at t_{k+1}.
    const motor::CurrentSample<T> adc = plant_.sample_currents();
    const motor::EncoderSample<T> enc = plant_.sample_encoder();
    const T vbus = plant_.sample_bus_voltage().voltage_V;
    update_speed(enc);
    const auto& mp = cfg_.motor;
    const T theta_e = static_cast<T>(mp.pole_pairs) * enc.angle_mech_rad;
    foc::FocStepInput<T> in;
    in.i_a_A = adc.current_A.a;
    in.i_b_A = adc.current_A.b;
    in.theta_rad = theta_e;
    in.omega_rad_s = static_cast<T>(mp.pole_pairs) * speed_est_mech_rad_s_;
    in.vbus_V = vbus;
    in.i_ref_A = i_ref_A;
    const foc::FocStepOutput<T> out = foc::isr_foc_step(loop_, in, step_cfg_);
    last_ = out;
    // The plant runs [t_k, t_{k+1}] with the duties computed at t_{k-1}.
    const auto& d = pending_duty_;
    plant_.step_pwm_period({d.a, d.b, d.c}, motor::GateState::kEnabled, cfg_.vbus_V, cfg_.load_torque_Nm,
                           cfg_.substeps);
    pending_duty_ = out.pwm.duty;
  }

  // Open-loop period with explicit duties and leg mask (six-step comparison), computed by the caller from
  // this boundary's samples; same one-period latency as step().
  void step_open_loop(const motor::Abc<T>& duties, typename motor::Inverter<T>::LegMask legs) {
    plant_.step_pwm_period({pending_open_.a, pending_open_.b, pending_open_.c}, motor::GateState::kEnabled,
                           cfg_.vbus_V, cfg_.load_torque_Nm, cfg_.substeps, pending_legs_);
    pending_open_ = duties;
    pending_legs_ = legs;
  }

  motor::MotorPlant<T>& plant() { return plant_; }
  const motor::MotorPlant<T>& plant() const { return plant_; }
  foc::CurrentLoop<T>& loop() { return loop_; }
  const foc::FocStepOutput<T>& last_step() const { return last_; }
  T speed_estimate_mech_rad_s() const { return speed_est_mech_rad_s_; }
  // True rotor-frame currents of the plant now (what an ideal sensor would read).
  foc::Dq<T> true_current_dq() const {
    const auto& s = plant_.motor().state();
    return {s.id_A, s.iq_A};
  }

  static motor::PlantConfig<T> plant_config(const CurrentLoopSimConfig<T>& c) {
    motor::PlantConfig<T> p;
    p.motor = c.motor;
    p.pwm_frequency_Hz = c.pwm_frequency_Hz;
    p.substeps = c.substeps;
    p.current_adc.full_scale_A = c.current_full_scale_A;
    p.current_adc.noise_rms_A = c.current_noise_rms_A;
    p.current_adc.phases = 2;
    p.encoder.counts_per_rev = c.encoder_counts_per_rev;
    p.inverter.dead_time_s = c.dead_time_s;
    return p;
  }

 private:
  // Second-order tracking loop on the encoder angle (critically damped at the configured bandwidth).
  void update_speed(const motor::EncoderSample<T>& enc) {
    const T two_pi = T(2) * std::numbers::pi_v<T>;
    T err = enc.angle_mech_rad - theta_est_mech_rad_;
    err -= two_pi * std::floor(err / two_pi + T(0.5));
    const T wn = two_pi * cfg_.speed_pll_bandwidth_Hz;
    const T ts = ts_s();
    speed_est_mech_rad_s_ += ts * wn * wn * err;
    theta_est_mech_rad_ += ts * (speed_est_mech_rad_s_ + T(2) * wn * err);
    theta_est_mech_rad_ -= two_pi * std::floor(theta_est_mech_rad_ / two_pi);
  }

  CurrentLoopSimConfig<T> cfg_;
  motor::MotorPlant<T> plant_;
  foc::CurrentLoop<T> loop_{};
  foc::FocStepConfig<T> step_cfg_{};
  foc::FocStepOutput<T> last_{};
  foc::Abc<T> pending_duty_{T(0.5), T(0.5), T(0.5)};
  motor::Abc<T> pending_open_{T(0.5), T(0.5), T(0.5)};
  typename motor::Inverter<T>::LegMask pending_legs_{true, true, true};
  T speed_est_mech_rad_s_{};
  T theta_est_mech_rad_{};
  bool valid_{false};
};

// Step-response figures of a sampled signal y[k] (one sample per PWM period) stepping from y0 to y_final
// at index k0.
template <typename T = double>
struct StepMetrics {
  T rise_time_s{};         // 10 % -> 90 % of the step, linearly interpolated between samples
  T overshoot{};           // (peak - final) / step, >= 0
  T settling_time_s{};     // last entry into the +-2 % band, from the step
  T steady_state_error{};  // |mean of the last 10 % of samples - reference| / step
};

template <typename T>
StepMetrics<T> step_metrics(const std::vector<T>& y, std::size_t k0, T y0, T reference, T ts_s) {
  StepMetrics<T> m;
  const T step = reference - y0;
  auto frac = [&](std::size_t k) { return (y[k] - y0) / step; };
  auto crossing = [&](T level) {
    for (std::size_t k = k0 + 1; k < y.size(); ++k) {
      if (frac(k) >= level) {
        const T a = frac(k - 1);
        const T b = frac(k);
        return (static_cast<T>(k - 1) + (level - a) / (b - a)) * ts_s;
      }
    }
    return static_cast<T>(y.size()) * ts_s;
  };
  m.rise_time_s = crossing(T(0.9)) - crossing(T(0.1));
  T peak = T(0);
  for (std::size_t k = k0; k < y.size(); ++k) peak = std::max(peak, frac(k));
  m.overshoot = std::max(peak - T(1), T(0));
  std::size_t last_out = k0;
  for (std::size_t k = k0; k < y.size(); ++k) {
    if (std::fabs(frac(k) - T(1)) > T(0.02)) last_out = k;
  }
  m.settling_time_s = static_cast<T>(last_out + 1 - k0) * ts_s;
  const std::size_t tail = std::max<std::size_t>(1, (y.size() - k0) / 10);
  T mean = T(0);
  for (std::size_t k = y.size() - tail; k < y.size(); ++k) mean += y[k];
  mean /= static_cast<T>(tail);
  m.steady_state_error = std::fabs(mean - reference) / std::fabs(step);
  return m;
}

// Closed-loop gain |Iq/Iq_ref| at frequency f on the plant: a sinusoidal q reference of amplitude_A around
// bias_A, a settling interval, then lock-in (correlation with sin and cos over whole periods) of the true
// plant current against the reference. The rotor should be speed-locked so that torque does not move it.
template <typename T>
T measure_q_gain(const CurrentLoopSimConfig<T>& cfg, T frequency_Hz, T amplitude_A, T bias_A = T(0)) {
  CurrentLoopSim<T> sim(cfg);
  const T ts = sim.ts_s();
  const T two_pi = T(2) * std::numbers::pi_v<T>;
  // Settle the bias first, then run the sine for >= 3 ms and >= 4 periods before measuring 8 periods.
  const int settle = static_cast<int>(std::lround(T(0.003) / ts));
  for (int k = 0; k < settle; ++k) sim.step({T(0), bias_A});
  const T period_s = T(1) / frequency_Hz;
  const int warm = static_cast<int>(std::ceil(std::max(T(0.003), T(4) * period_s) / ts));
  const int meas = static_cast<int>(std::lround(T(8) * period_s / ts));
  T ry_s = T(0), ry_c = T(0), rr_s = T(0), rr_c = T(0);
  for (int k = 0; k < warm + meas; ++k) {
    const T t = static_cast<T>(k) * ts;
    const T r = amplitude_A * std::sin(two_pi * frequency_Hz * t);
    sim.step({T(0), bias_A + r});
    if (k < warm) continue;
    // The plant current now is at t + ts (the end of this period); the reference was set at t.
    const T y = sim.true_current_dq().q - bias_A;
    const T ty = t + ts;
    ry_s += y * std::sin(two_pi * frequency_Hz * ty);
    ry_c += y * std::cos(two_pi * frequency_Hz * ty);
    const T rt = r;
    rr_s += rt * std::sin(two_pi * frequency_Hz * t);
    rr_c += rt * std::cos(two_pi * frequency_Hz * t);
  }
  return std::hypot(ry_s, ry_c) / std::hypot(rr_s, rr_c);
}

// Frequency where the measured closed-loop gain first falls below 1/sqrt(2), by bisection between lo and
// hi (the gain must be above the threshold at lo and below it at hi).
template <typename T>
T measure_q_bandwidth_Hz(const CurrentLoopSimConfig<T>& cfg, T amplitude_A, T lo_Hz, T hi_Hz,
                         int iterations = 14) {
  const T target = T(1) / std::sqrt(T(2));
  for (int i = 0; i < iterations; ++i) {
    const T mid = std::sqrt(lo_Hz * hi_Hz);
    (measure_q_gain(cfg, mid, amplitude_A) > target ? lo_Hz : hi_Hz) = mid;
  }
  return std::sqrt(lo_Hz * hi_Hz);
}

}  // namespace focrt::sim
