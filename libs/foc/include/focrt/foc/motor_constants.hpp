// Conversions between a PMSM's constants (flux linkage, torque constant, KV, back-EMF constant) and
// between mechanical and electrical angle and speed, in the conventions of docs/conventions.md: KV is
// mechanical RPM per volt of line-to-line PEAK back-EMF, torque constant multiplies amplitude-invariant i_q.
// Pure functions. This unit must never mix the seed's DC-motor Kt = 60/(2 pi KV) into the dq torque
// equation: that identity is offered only as kt_from_kv_dc_equivalent() for datasheet comparison.
#pragma once

#include "focrt/foc/angle.hpp"
#include "focrt/foc/constants.hpp"

namespace focrt::foc {

// Kt_q = (3/2) p lambda [N m / A], the factor on amplitude-invariant i_q.
template <typename T>
[[nodiscard]] constexpr T torque_constant_Nm_A(int pole_pairs, T flux_linkage_Wb) {
  return kThreeHalves<T> * static_cast<T>(pole_pairs) * flux_linkage_Wb;
}

// tau = (3/2) p (lambda iq + (Ld - Lq) id iq).
template <typename T>
[[nodiscard]] inline T electromagnetic_torque_Nm(int pole_pairs, T flux_linkage_Wb, T ld_H, T lq_H, T id_A,
                                                 T iq_A) {
  return kThreeHalves<T> * static_cast<T>(pole_pairs) *
         (flux_linkage_Wb * iq_A + (ld_H - lq_H) * id_A * iq_A);
}

// KV = 60 / (2 pi sqrt(3) p lambda)  <=>  lambda = 60 / (2 pi sqrt(3) p KV).
template <typename T>
[[nodiscard]] constexpr T flux_linkage_from_kv(T kv_rpm_V, int pole_pairs) {
  return T(60) / (kTwoPi<T> * kSqrt3<T> * static_cast<T>(pole_pairs) * kv_rpm_V);
}

template <typename T>
[[nodiscard]] constexpr T kv_from_flux_linkage(T flux_linkage_Wb, int pole_pairs) {
  return T(60) / (kTwoPi<T> * kSqrt3<T> * static_cast<T>(pole_pairs) * flux_linkage_Wb);
}

// Line-to-line peak back-EMF per mechanical rad/s: sqrt(3) p lambda [V s / rad].
template <typename T>
[[nodiscard]] inline T back_emf_constant_V_s_rad(int pole_pairs, T flux_linkage_Wb) {
  return kSqrt3<T> * static_cast<T>(pole_pairs) * flux_linkage_Wb;
}

// Kt_q from KV: (sqrt(3)/2) * 60 / (2 pi KV).
template <typename T>
[[nodiscard]] constexpr T torque_constant_from_kv_Nm_A(T kv_rpm_V) {
  return kSqrt3Over2<T> * T(60) / (kTwoPi<T> * kv_rpm_V);
}

// The seed's Kt = 60 / (2 pi KV): the DC-equivalent constant, torque per DC-equivalent current
// (sqrt(3)/2) i_q for focrt's line-line-peak KV. Not the factor on i_q.
template <typename T>
[[nodiscard]] inline T kt_from_kv_dc_equivalent(T kv_rpm_V) {
  return T(60) / (kTwoPi<T> * kv_rpm_V);
}

// Electrical angle in [0, 2 pi). The mechanical angle is wrapped first so p * theta stays small.
template <typename T>
[[nodiscard]] inline T electrical_angle_rad(T theta_mech_rad, int pole_pairs) {
  return wrap_angle_2pi_rad(static_cast<T>(pole_pairs) * wrap_angle_2pi_rad(theta_mech_rad));
}

template <typename T>
[[nodiscard]] inline T electrical_speed_rad_s(T omega_mech_rad_s, int pole_pairs) {
  return static_cast<T>(pole_pairs) * omega_mech_rad_s;
}

template <typename T>
[[nodiscard]] inline T mechanical_speed_rad_s(T omega_e_rad_s, int pole_pairs) {
  return omega_e_rad_s / static_cast<T>(pole_pairs);
}

}  // namespace focrt::foc
