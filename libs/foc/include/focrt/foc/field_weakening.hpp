// Field weakening: when the current loop's voltage demand nears the inverter limit, an integrator drives
// the d-current reference negative so that lambda_eff = lambda + L*id shrinks and the back-EMF leaves
// headroom for i_q. Bounded by max_negative_id_A and by the current-limit circle (|I| <= Imax; what is
// left for i_q is current_circle_q_limit_A). Also the steady-state analytic relations used to check it.
// The ISR part never allocates; it must never push |id| beyond its bounds, and the q limit is 0, never
// NaN, when |id| already uses the whole current circle.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

namespace focrt::foc {

template <typename T>
struct FieldWeakeningConfig {
  bool enabled = true;
  T voltage_threshold_ratio{T(0.95)};  // |V|/Vmax above which id is driven negative
  T gain_A_s{};                        // dId/dt [A/s] per unit of (|V|/Vmax - threshold)
  T max_negative_id_A{};               // magnitude (>= 0) of the most negative id allowed
  T max_current_A{};                   // current circle radius Imax
  T ts_s{};
};

template <typename T>
struct FieldWeakeningOutput {
  T id_ref_A{};         // id command plus the field-weakening contribution
  T id_weakening_A{};   // the integrator's contribution alone (<= 0)
  bool active = false;  // contribution is non-zero
};

// RT: the q-current limit sqrt(Imax^2 - id^2) that the current circle leaves beside id; 0 when |id| >= Imax.
template <typename T>
[[nodiscard]] inline T current_circle_q_limit_A(T max_current_A, T id_A) {
  const T room = max_current_A * max_current_A - id_A * id_A;
  return std::sqrt(room > T(0) ? room : T(0));
}

template <typename T>
class FieldWeakening {
 public:
  FieldWeakening() = default;
  explicit FieldWeakening(const FieldWeakeningConfig<T>& config) : config_(config) {}
  void configure(const FieldWeakeningConfig<T>& config) { config_ = config; }
  [[nodiscard]] const FieldWeakeningConfig<T>& config() const { return config_; }

  // RT: one step. voltage_magnitude_V is the current loop's |V| (last step), voltage_limit_V its Vmax;
  // id_command_A the caller's own d reference (0 for a surface-mount motor).
  FieldWeakeningOutput<T> isr_update(T voltage_magnitude_V, T voltage_limit_V, T id_command_A = T(0)) {
    FieldWeakeningOutput<T> out;
    const T imax = std::max(config_.max_current_A, T(0));
    const T id_floor = -std::min(std::max(config_.max_negative_id_A, T(0)), imax);
    if (config_.enabled && voltage_limit_V > T(0) && std::isfinite(voltage_magnitude_V)) {
      const T excess = voltage_magnitude_V / voltage_limit_V - config_.voltage_threshold_ratio;
      id_fw_ -= config_.gain_A_s * config_.ts_s * excess;
      id_fw_ = std::clamp(id_fw_, id_floor, T(0));
    } else if (!config_.enabled) {
      id_fw_ = T(0);
    }
    out.id_weakening_A = id_fw_;
    out.id_ref_A = std::clamp(id_command_A + id_fw_, id_floor, imax);
    out.active = id_fw_ < T(0);
    return out;
  }

  void reset() { id_fw_ = T(0); }
  [[nodiscard]] T id_weakening_A() const { return id_fw_; }

 private:
  FieldWeakeningConfig<T> config_{};
  T id_fw_{};
};

// lambda_eff = lambda + L id (id < 0 weakens).
template <typename T>
[[nodiscard]] inline T lambda_effective_Wb(T flux_linkage_Wb, T inductance_H, T id_A) {
  return flux_linkage_Wb + inductance_H * id_A;
}

// Highest electrical speed at which (id = 0, iq) fits the voltage limit in steady state (surface-mount,
// Ld = Lq = L): (L iq w)^2 + (R iq + w lambda)^2 = Vmax^2. Empty if even w = 0 does not fit (R iq > Vmax).
template <typename T>
[[nodiscard]] inline std::optional<T> base_speed_rad_s(T voltage_limit_V, T flux_linkage_Wb, T inductance_H,
                                                       T resistance_ohm, T iq_A) {
  const T a = inductance_H * inductance_H * iq_A * iq_A + flux_linkage_Wb * flux_linkage_Wb;
  const T b = T(2) * resistance_ohm * iq_A * flux_linkage_Wb;
  const T c = resistance_ohm * resistance_ohm * iq_A * iq_A - voltage_limit_V * voltage_limit_V;
  const T disc = b * b - T(4) * a * c;
  if (!(a > T(0)) || c > T(0) || disc < T(0)) return std::nullopt;
  return (-b + std::sqrt(disc)) / (T(2) * a);
}

// The least negative id that keeps (id, iq) on or inside the voltage limit at electrical speed w in
// steady state (surface-mount): (R id - w L iq)^2 + (R iq + w (lambda + L id))^2 = Vmax^2. Returns 0 when
// no weakening is needed, empty when no real id reaches the circle.
template <typename T>
[[nodiscard]] inline std::optional<T> required_id_for_speed_A(T omega_e_rad_s, T voltage_limit_V,
                                                              T flux_linkage_Wb, T inductance_H,
                                                              T resistance_ohm, T iq_A) {
  const T w = omega_e_rad_s;
  const T l = inductance_H;
  const T r = resistance_ohm;
  auto v2 = [&](T id) {
    const T vd = r * id - w * l * iq_A;
    const T vq = r * iq_A + w * (flux_linkage_Wb + l * id);
    return vd * vd + vq * vq;
  };
  if (v2(T(0)) <= voltage_limit_V * voltage_limit_V) return T(0);
  const T a = r * r + w * w * l * l;
  const T b = T(2) * (-r * w * l * iq_A + w * l * (r * iq_A + w * flux_linkage_Wb));
  const T vq0 = r * iq_A + w * flux_linkage_Wb;
  const T c = w * w * l * l * iq_A * iq_A + vq0 * vq0 - voltage_limit_V * voltage_limit_V;
  const T disc = b * b - T(4) * a * c;
  if (!(a > T(0)) || disc < T(0)) return std::nullopt;
  return (-b + std::sqrt(disc)) / (T(2) * a);
}

}  // namespace focrt::foc
