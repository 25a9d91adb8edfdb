// Winding temperature estimate (the seed's section-14 first-order model, with the cooling term made
// dimensionally right) and linear current derating between a derate and a fault temperature (moteus
// semantics). update() is a few multiplies, real-time safe (the firmware runs it in its 1 kHz main loop, the
// supervisor on the host); the peak-allowance helper uses log and is for configuration / supervision. The
// model must never be trusted above the temperatures its parameters were identified for, and the derating
// must never return a scale outside [0, 1].
//
// C dT/dt = P_loss - (T - T_amb)/R_th, forward Euler at Ts:
//   T[n] = T[n-1] + P*Ts/C - (T[n-1] - T_amb)*Ts/(R_th*C).
// (The seed writes the cooling term as (T - T_amb)/R_th, which is a power, not a temperature step.)
// Euler is stable for Ts < 2 R_th C and within a relative Ts/(2 R_th C) of the exact response.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "focrt/foc/constants.hpp"

namespace focrt::foc {

template <typename T>
struct ThermalConfig {
  T resistance_ohm{};          // phase resistance, copper loss P = (3/2) R (id^2 + iq^2)
  T thermal_resistance_K_W{};  // winding to ambient
  T thermal_capacity_J_K{};    // winding thermal mass
  T ambient_C{T(25)};
  T derate_temperature_C{T(70)};  // current limit starts falling here
  T fault_temperature_C{T(80)};   // current limit reaches zero here
  T ts_s{};
};

// Copper loss of a three-phase winding carrying amplitude-invariant (id, iq): each phase carries peak
// |I| = sqrt(id^2 + iq^2), RMS |I|/sqrt(2), so 3 * R * |I|^2 / 2.
template <typename T>
[[nodiscard]] inline T copper_loss_W(T resistance_ohm, T id_A, T iq_A) {
  return kThreeHalves<T> * resistance_ohm * (id_A * id_A + iq_A * iq_A);
}

// Scale in [0, 1]: 1 up to the derate temperature, linear to 0 at the fault temperature, 0 above.
template <typename T>
[[nodiscard]] inline T thermal_derate_scale(T temperature_C, T derate_temperature_C, T fault_temperature_C) {
  if (!(temperature_C == temperature_C)) return T(0);  // NaN: no estimate, no current
  if (temperature_C <= derate_temperature_C) return T(1);
  if (temperature_C >= fault_temperature_C || !(fault_temperature_C > derate_temperature_C)) return T(0);
  return (fault_temperature_C - temperature_C) / (fault_temperature_C - derate_temperature_C);
}

template <typename T>
class ThermalModel {
 public:
  ThermalModel() = default;
  explicit ThermalModel(const ThermalConfig<T>& config) : config_(config), temperature_C_(config.ambient_C) {}

  void configure(const ThermalConfig<T>& config) {
    config_ = config;
    temperature_C_ = config.ambient_C;
  }
  [[nodiscard]] const ThermalConfig<T>& config() const { return config_; }

  // RT: one step of ts_s with a known loss power.
  T update_power(T loss_W) {
    const T c = config_.thermal_capacity_J_K;
    const T k = config_.ts_s / c;
    temperature_C_ += loss_W * k - (temperature_C_ - config_.ambient_C) * k / config_.thermal_resistance_K_W;
    return temperature_C_;
  }

  // RT: one step of ts_s from the dq currents (copper loss only).
  T update(T id_A, T iq_A) { return update_power(copper_loss_W(config_.resistance_ohm, id_A, iq_A)); }

  void reset(T temperature_C) { temperature_C_ = temperature_C; }
  [[nodiscard]] T temperature_C() const { return temperature_C_; }

  [[nodiscard]] T derate_scale() const {
    return thermal_derate_scale(temperature_C_, config_.derate_temperature_C, config_.fault_temperature_C);
  }
  [[nodiscard]] T current_limit_A(T max_current_A) const { return max_current_A * derate_scale(); }

  // Not RT: how long a constant current |I| (amplitude-invariant peak) can flow, from the present
  // estimate, before the winding reaches the derate temperature (exact first-order solution; infinity if
  // the steady state stays below it, 0 if already there).
  [[nodiscard]] T time_to_derate_s(T current_A) const {
    const T p = copper_loss_W(config_.resistance_ohm, current_A, T(0));
    const T t_inf = config_.ambient_C + p * config_.thermal_resistance_K_W;
    const T t_lim = config_.derate_temperature_C;
    if (temperature_C_ >= t_lim) return T(0);
    if (t_inf <= t_lim) return std::numeric_limits<T>::infinity();
    const T tau = config_.thermal_resistance_K_W * config_.thermal_capacity_J_K;
    return -tau * std::log((t_lim - t_inf) / (temperature_C_ - t_inf));
  }

 private:
  ThermalConfig<T> config_{};
  T temperature_C_{T(25)};
};

// Steady-state current (amplitude-invariant peak) that holds the winding at temperature_C forever.
template <typename T>
[[nodiscard]] inline T continuous_current_A(const ThermalConfig<T>& config, T temperature_C) {
  const T p = (temperature_C - config.ambient_C) / config.thermal_resistance_K_W;
  if (!(p > T(0)) || !(config.resistance_ohm > T(0))) return T(0);
  return std::sqrt(p / (kThreeHalves<T> * config.resistance_ohm));
}

}  // namespace focrt::foc
