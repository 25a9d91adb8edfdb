// Parameters of the PMSM plant: electrical (R, Ld, Lq, flux linkage, pole pairs), mechanical (J, viscous and
// Coulomb friction), thermal (lumped winding capacity and resistance to ambient, copper temperature
// coefficient) and ratings. Plain data with units in every name; the conventions (peak flux linkage,
// amplitude-invariant dq, KV on line-line peak back-EMF) are those of docs/conventions.md. This unit never
// holds state or computes dynamics.
#pragma once

#include "focrt/foc/motor_constants.hpp"

namespace focrt::motor {

template <typename T = double>
struct MotorParams {
  // Electrical. resistance_ohm is per phase (star equivalent) at resistance_ref_temp_C.
  T resistance_ohm{};
  T resistance_ref_temp_C{T(25)};
  T resistance_tempco_per_K{T(0.00393)};  // copper; 0 makes R independent of temperature
  T ld_H{};
  T lq_H{};
  T flux_linkage_Wb{};  // peak PM flux linked by one phase
  int pole_pairs{1};

  // Mechanical (rotor alone unless a preset says otherwise).
  T inertia_kgm2{};
  T viscous_Nms_rad{};
  T coulomb_Nm{};

  // Thermal: C dT/dt = P_cu(T) - (T - T_amb)/R_th, one lumped winding node.
  T thermal_capacity_J_K{};
  T thermal_resistance_K_W{};
  T ambient_C{T(25)};

  // Ratings. Currents are dq-vector magnitudes (= peak phase amplitudes).
  T continuous_current_A{};
  T peak_current_A{};
  T peak_time_s{};
  T max_speed_mech_rad_s{};
  T nominal_bus_V{};
};

// Torque constant on i_q: tau = kt_q * i_q for i_d = 0 (docs/conventions.md; libs/foc motor_constants.hpp).
template <typename T>
constexpr T kt_q_Nm_A(const MotorParams<T>& p) {
  return foc::torque_constant_Nm_A(p.pole_pairs, p.flux_linkage_Wb);
}

// KV on line-line peak back-EMF (libs/foc motor_constants.hpp).
template <typename T>
constexpr T kv_rpm_V(const MotorParams<T>& p) {
  return foc::kv_from_flux_linkage(p.flux_linkage_Wb, p.pole_pairs);
}

// Phase resistance at a winding temperature (linear copper model, never below 1 % of the reference value).
template <typename T>
T resistance_at(const MotorParams<T>& p, T winding_temp_C) {
  const T k = T(1) + p.resistance_tempco_per_K * (winding_temp_C - p.resistance_ref_temp_C);
  return p.resistance_ohm * (k < T(0.01) ? T(0.01) : k);
}

template <typename To, typename From>
MotorParams<To> params_cast(const MotorParams<From>& p) {
  MotorParams<To> r;
  r.resistance_ohm = static_cast<To>(p.resistance_ohm);
  r.resistance_ref_temp_C = static_cast<To>(p.resistance_ref_temp_C);
  r.resistance_tempco_per_K = static_cast<To>(p.resistance_tempco_per_K);
  r.ld_H = static_cast<To>(p.ld_H);
  r.lq_H = static_cast<To>(p.lq_H);
  r.flux_linkage_Wb = static_cast<To>(p.flux_linkage_Wb);
  r.pole_pairs = p.pole_pairs;
  r.inertia_kgm2 = static_cast<To>(p.inertia_kgm2);
  r.viscous_Nms_rad = static_cast<To>(p.viscous_Nms_rad);
  r.coulomb_Nm = static_cast<To>(p.coulomb_Nm);
  r.thermal_capacity_J_K = static_cast<To>(p.thermal_capacity_J_K);
  r.thermal_resistance_K_W = static_cast<To>(p.thermal_resistance_K_W);
  r.ambient_C = static_cast<To>(p.ambient_C);
  r.continuous_current_A = static_cast<To>(p.continuous_current_A);
  r.peak_current_A = static_cast<To>(p.peak_current_A);
  r.peak_time_s = static_cast<To>(p.peak_time_s);
  r.max_speed_mech_rad_s = static_cast<To>(p.max_speed_mech_rad_s);
  r.nominal_bus_V = static_cast<To>(p.nominal_bus_V);
  return r;
}

}  // namespace focrt::motor
