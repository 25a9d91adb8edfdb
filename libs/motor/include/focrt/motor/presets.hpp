// Representative parameter sets for the motors the FOC reference names (an X4114-class 22-pole outrunner and
// a 4822-class gimbal/robot outrunner with 11 A continuous / 15 A peak) plus an interior-PM servo with
// Ld != Lq for the salient code paths. These are class values derived in docs/motor-model.md from typical
// datasheet figures (KV, line-line R and L, rotor mass and radius); they are not any one vendor's datasheet.
// kMotorPresets is the one table of their names (a deployment's sim_preset, focrt-fw-sim's --motor); this
// unit only returns data.
#pragma once

#include <array>
#include <cstddef>

#include "focrt/foc/motor_constants.hpp"
#include "focrt/motor/params.hpp"

namespace focrt::motor {

// X4114-class outrunner: 11 pole pairs, KV 340 rpm/V, 0.12 ohm / 60 uH line-line, 31 A continuous (seed
// section 16), 60 g bell at r = 19..23 mm.
template <typename T = double>
MotorParams<T> x4114_class() {
  MotorParams<T> p;
  p.resistance_ohm = T(0.060);
  p.ld_H = T(30e-6);
  p.lq_H = T(30e-6);
  p.pole_pairs = 11;
  p.flux_linkage_Wb = foc::flux_linkage_from_kv<T>(T(340), 11);
  p.inertia_kgm2 = T(2.7e-5);
  p.viscous_Nms_rad = T(5e-6);
  p.coulomb_Nm = T(0.003);
  p.thermal_capacity_J_K = T(80);
  p.thermal_resistance_K_W = T(0.67);
  p.ambient_C = T(25);
  p.continuous_current_A = T(31);
  p.peak_current_A = T(50);
  p.peak_time_s = T(5);
  p.max_speed_mech_rad_s = T(900);
  p.nominal_bus_V = T(24);
  return p;
}

// 4822-class outrunner: 11 pole pairs, KV 90 rpm/V, 0.5 ohm / 300 uH line-line, 11 A continuous / 15 A
// peak for < 5 s (seed section 14), 90 g bell at r = 20..24 mm.
template <typename T = double>
MotorParams<T> gimbal_4822_class() {
  MotorParams<T> p;
  p.resistance_ohm = T(0.25);
  p.ld_H = T(150e-6);
  p.lq_H = T(150e-6);
  p.pole_pairs = 11;
  p.flux_linkage_Wb = foc::flux_linkage_from_kv<T>(T(90), 11);
  p.inertia_kgm2 = T(4.4e-5);
  p.viscous_Nms_rad = T(1e-5);
  p.coulomb_Nm = T(0.005);
  p.thermal_capacity_J_K = T(100);
  p.thermal_resistance_K_W = T(1.27);
  p.ambient_C = T(25);
  p.continuous_current_A = T(11);
  p.peak_current_A = T(15);
  p.peak_time_s = T(5);
  p.max_speed_mech_rad_s = T(230);
  p.nominal_bus_V = T(24);
  return p;
}

// Interior-PM servo class (salient, Lq = 2 Ld): 4 pole pairs, KV 115 rpm/V, 48 V bus.
template <typename T = double>
MotorParams<T> ipm_servo_class() {
  MotorParams<T> p;
  p.resistance_ohm = T(0.20);
  p.ld_H = T(300e-6);
  p.lq_H = T(600e-6);
  p.pole_pairs = 4;
  p.flux_linkage_Wb = T(0.012);
  p.inertia_kgm2 = T(2.0e-4);
  p.viscous_Nms_rad = T(2e-5);
  p.coulomb_Nm = T(0.01);
  p.thermal_capacity_J_K = T(250);
  p.thermal_resistance_K_W = T(1.0);
  p.ambient_C = T(25);
  p.continuous_current_A = T(10);
  p.peak_current_A = T(30);
  p.peak_time_s = T(2);
  p.max_speed_mech_rad_s = T(600);
  p.nominal_bus_V = T(48);
  return p;
}

// A named preset: `name` is the spelling a deployment's sim_preset and focrt-fw-sim's --motor take.
template <typename T>
struct MotorPreset {
  const char* name;
  MotorParams<T> (*make)();
};

inline constexpr std::size_t kMotorPresetCount = 3;

// Every preset, the first being the default (a deployment motor's sim_preset, focrt-fw-sim's --motor).
template <typename T = double>
inline constexpr std::array<MotorPreset<T>, kMotorPresetCount> kMotorPresets{{
    {"x4114_class", &x4114_class<T>},
    {"gimbal_4822_class", &gimbal_4822_class<T>},
    {"ipm_servo_class", &ipm_servo_class<T>},
}};

// The preset called `name` (a NUL-terminated string), nullptr if there is none.
template <typename T = double>
constexpr const MotorPreset<T>* find_motor_preset(const char* name) noexcept {
  if (name == nullptr) return nullptr;
  for (const MotorPreset<T>& p : kMotorPresets<T>) {
    std::size_t i = 0;
    while (p.name[i] != '\0' && p.name[i] == name[i]) ++i;
    if (p.name[i] == '\0' && name[i] == '\0') return &p;
  }
  return nullptr;
}

}  // namespace focrt::motor
