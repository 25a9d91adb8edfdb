// The servo's configuration: one plain struct whose serialize() visitor is the schema table — every field
// with its seed/moteus key, unit, range, one line of documentation and (as the in-class initializer)
// default, in one place. The same visitor drives key lookup for the diagnostic `conf get/set` (below,
// freestanding: no heap, no strings beyond the literals), enumeration and telemetry, and the host's table
// of the keys a deployment may set (libs/config firmware_schema.hpp). NaN means "not set" where the schema
// allows it (the current-loop gains then come from servo.current_bw_hz). Nothing here runs in the ISR, and
// nothing here may ever accept a value outside its range.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>

namespace focrt::fw {

struct FieldInfo {
  const char* key;
  const char* unit;
  float min;
  float max;
  bool nan_allowed = false;
  const char* doc = "";  // one line for the documentation (docs/firmware.md's table is generated from it)
  bool min_or_max_only = false;  // two choices, min and max: nothing between them works
};

template <typename T>
struct ServoConfig {
  static constexpr T kNaN = std::numeric_limits<T>::quiet_NaN();

  // servo.*
  T pwm_rate_Hz = T(40000);
  T current_bw_Hz = T(1000);
  // NaN: g·2π·bw·L and g·2π·bw·R, g chosen so the sampled loop's −3 dB point is current_bw_Hz (derive())
  T pid_dq_kp_V_A = kNaN;
  T pid_dq_ki_V_A_s = kNaN;
  T pid_position_kp_Nm_rev = T(10);
  T pid_position_ki_Nm_rev_s = T(0);
  T pid_position_kd_Nm_s_rev = T(0.2);
  T pid_position_ilimit_Nm = T(0);
  T max_current_A = T(20);   // continuous limit (dq vector magnitude)
  T peak_current_A = T(30);  // allowed for servo.peak_time_s from a full I²t budget
  T peak_time_s = T(2);
  T overcurrent_trip_ratio = T(1.25);  // per-sample trip at this × peak_current_A (comparator model)
  T derate_temperature_C = T(50);
  T fault_temperature_C = T(75);
  T default_timeout_s = T(0.1);    // NaN: watchdog off
  std::int32_t timeout_mode = 12;  // 12 damping, 0 freewheel
  T max_voltage_V = T(46);         // over-voltage fault
  T min_voltage_V = T(8);          // under-voltage fault
  T max_voltage_ratio = T(0.97);   // usable fraction of Vbus/√3
  T max_velocity_rev_s = T(500);   // above this no torque is applied in the direction of motion
  T default_velocity_limit_rev_s = kNaN;
  T default_accel_limit_rev_s2 = kNaN;
  T flux_brake_min_voltage_V = T(44);
  T flux_brake_resistance_ohm = T(0.1);
  bool field_weakening_enable = false;
  T field_weakening_threshold = T(0.95);
  T field_weakening_gain_A_s = T(50000);
  T field_weakening_max_id_A = T(10);
  T delay_comp_periods = T(1.5);
  // encoder.*
  std::uint32_t encoder_cpr = 16384;
  T encoder_pll_filter_Hz = T(400);
  T encoder_offset_rev = T(0);         // encoder reading at electrical angle 0 (d axis on phase a)
  T encoder_max_speed_rev_s = T(200);  // fastest real motion; the jump threshold follows from it
  // motor.*
  std::int32_t motor_poles = 22;
  bool motor_invert = false;
  T motor_resistance_ohm = T(0.06);
  T motor_inductance_H = T(30e-6);
  T motor_kv_rpm_V = T(340);  // line-line peak back-EMF (docs/conventions.md)
  T motor_thermal_capacity_J_K = T(80);
  T motor_thermal_resistance_K_W = T(0.67);
  T motor_ambient_C = T(25);

  // constexpr so the host can build its table of the firmware's keys at compile time (libs/config).
  template <class A>
  constexpr void serialize(A* a) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    a->visit(FieldInfo{"servo.pwm_rate_hz", "Hz", 15000.0f, 60000.0f, false, "PWM and ISR rate"},
             &pwm_rate_Hz);
    a->visit(FieldInfo{"servo.current_bw_hz", "Hz", 10.0f, 5000.0f, false,
                       "current-loop bandwidth the dq gains are designed for (when pid_dq.kp/ki are NaN)"},
             &current_bw_Hz);
    a->visit(
        FieldInfo{"servo.pid_dq.kp", "V/A", 0.0f, 1000.0f, true,
                  "dq current-loop proportional gain; NaN: designed from current_bw_hz for the sampled loop"},
        &pid_dq_kp_V_A);
    a->visit(
        FieldInfo{"servo.pid_dq.ki", "V/(A s)", 0.0f, 1e7f, true,
                  "dq current-loop integral gain; NaN: designed from current_bw_hz for the sampled loop"},
        &pid_dq_ki_V_A_s);
    a->visit(FieldInfo{"servo.pid_position.kp", "N m/rev", 0.0f, 1e5f, false,
                       "position-loop stiffness per motor revolution (scaled by each command's kp_scale)"},
             &pid_position_kp_Nm_rev);
    a->visit(
        FieldInfo{"servo.pid_position.ki", "N m/(rev s)", 0.0f, 1e6f, false, "position-loop integral gain"},
        &pid_position_ki_Nm_rev_s);
    a->visit(FieldInfo{"servo.pid_position.kd", "N m s/rev", 0.0f, 1e3f, false,
                       "position-loop damping (scaled by each command's kd_scale)"},
             &pid_position_kd_Nm_s_rev);
    a->visit(FieldInfo{"servo.pid_position.ilimit", "N m", 0.0f, 100.0f, false,
                       "bound of the position loop's integral torque"},
             &pid_position_ilimit_Nm);
    a->visit(FieldInfo{"servo.max_current_A", "A", 0.0f, 500.0f, false,
                       "continuous current limit (dq vector magnitude); at most peak_current_A"},
             &max_current_A);
    a->visit(FieldInfo{"servo.peak_current_A", "A", 0.0f, 500.0f, false,
                       "current allowed for peak_time_s from a full I²t budget"},
             &peak_current_A);
    a->visit(FieldInfo{"servo.peak_time_s", "s", 0.0f, 60.0f, false,
                       "time peak_current_A may flow from a full I²t budget"},
             &peak_time_s);
    a->visit(FieldInfo{"servo.overcurrent_trip_ratio", "", 1.2f, 1.3f, false,
                       "per-sample overcurrent trip at this × peak_current_A (fault 33)"},
             &overcurrent_trip_ratio);
    a->visit(FieldInfo{"servo.derate_temperature", "C", -40.0f, 200.0f, false,
                       "temperature where the current limit starts to derate (to zero at fault_temperature)"},
             &derate_temperature_C);
    a->visit(FieldInfo{"servo.fault_temperature", "C", -40.0f, 200.0f, false,
                       "over-temperature fault (fault 38); above derate_temperature"},
             &fault_temperature_C);
    a->visit(FieldInfo{"servo.default_timeout_s", "s", 0.0f, 100.0f, true,
                       "command watchdog in modes 8, 9, 10, 12 (mode 11 when it fires); NaN: off"},
             &default_timeout_s);
    a->visit(FieldInfo{"servo.timeout_mode", "mode", 0.0f, 12.0f, false,
                       "what the watchdog leaves the motor in: 12 damping, 0 freewheel", true},
             &timeout_mode);
    a->visit(FieldInfo{"servo.max_voltage", "V", 5.0f, 100.0f, false,
                       "bus over-voltage fault (fault 34); above min_voltage"},
             &max_voltage_V);
    a->visit(FieldInfo{"servo.min_voltage", "V", 0.0f, 100.0f, false, "bus under-voltage fault (fault 40)"},
             &min_voltage_V);
    a->visit(FieldInfo{"servo.max_voltage_ratio", "", 0.1f, 1.0f, false,
                       "usable fraction of Vbus/√3 for the voltage vector"},
             &max_voltage_ratio);
    a->visit(FieldInfo{"servo.max_velocity", "rev/s", 0.0f, 1e4f, false,
                       "above this speed no torque is applied in the direction of motion"},
             &max_velocity_rev_s);
    a->visit(FieldInfo{"servo.default_velocity_limit", "rev/s", 0.0f, kInf, true,
                       "velocity limit of position commands that set none; NaN: no limit"},
             &default_velocity_limit_rev_s);
    a->visit(FieldInfo{"servo.default_accel_limit", "rev/s^2", 0.0f, kInf, true,
                       "acceleration limit of position commands that set none; NaN: no limit"},
             &default_accel_limit_rev_s2);
    a->visit(FieldInfo{"servo.flux_brake_min_voltage", "V", 0.0f, 100.0f, false,
                       "bus voltage above which d current dissipates energy (flux braking)"},
             &flux_brake_min_voltage_V);
    a->visit(FieldInfo{"servo.flux_brake_resistance_ohm", "ohm", 0.001f, 100.0f, false,
                       "flux braking: d current = (Vbus − flux_brake_min_voltage) / this"},
             &flux_brake_resistance_ohm);
    a->visit(FieldInfo{"servo.field_weakening_enable", "bool", 0.0f, 1.0f, false, "field weakening on"},
             &field_weakening_enable);
    a->visit(FieldInfo{"servo.field_weakening_threshold", "", 0.5f, 1.0f, false,
                       "field weakening starts at this fraction of the available voltage"},
             &field_weakening_threshold);
    a->visit(FieldInfo{"servo.field_weakening_gain_A_s", "A/s", 0.0f, 1e7f, false,
                       "field-weakening integrator gain"},
             &field_weakening_gain_A_s);
    a->visit(FieldInfo{"servo.field_weakening_max_id_A", "A", 0.0f, 500.0f, false,
                       "largest negative d current field weakening applies"},
             &field_weakening_max_id_A);
    a->visit(FieldInfo{"servo.delay_comp_periods", "periods", 0.0f, 3.0f, false,
                       "PWM periods the inverse Park angle is advanced to compensate the loop delay"},
             &delay_comp_periods);
    a->visit(FieldInfo{"encoder.cpr", "counts", 16.0f, 16777216.0f, false,
                       "encoder counts per mechanical revolution"},
             &encoder_cpr);
    a->visit(FieldInfo{"encoder.pll_filter_hz", "Hz", 10.0f, 5000.0f, false,
                       "bandwidth of the encoder's type-II PLL (position, velocity)"},
             &encoder_pll_filter_Hz);
    a->visit(FieldInfo{"encoder.offset_rev", "rev", 0.0f, 1.0f, false,
                       "encoder reading at electrical angle 0 (d axis on phase a)"},
             &encoder_offset_rev);
    a->visit(FieldInfo{"encoder.max_speed_rev_s", "rev/s", 1.0f, 2000.0f, false,
                       "fastest real motion; a larger jump between samples is an encoder fault (35)"},
             &encoder_max_speed_rev_s);
    a->visit(FieldInfo{"motor.poles", "", 0.0f, 100.0f, false,
                       "magnet poles (an even number: twice the pole pairs); 0: not configured, a command "
                       "to a driving mode faults (36)"},
             &motor_poles);
    a->visit(FieldInfo{"motor.invert", "bool", 0.0f, 1.0f, false,
                       "swap phases b and c and negate the encoder (at the HAL boundary)"},
             &motor_invert);
    a->visit(FieldInfo{"motor.resistance_ohm", "ohm", 1e-4f, 100.0f, false, "phase resistance"},
             &motor_resistance_ohm);
    a->visit(FieldInfo{"motor.inductance_H", "H", 1e-7f, 1.0f, false, "phase inductance"},
             &motor_inductance_H);
    a->visit(
        FieldInfo{
            "motor.Kv", "rpm/V", 1.0f, 1e5f, false,
            "speed constant, line-line peak back-EMF (docs/conventions.md); gives Kt and the flux linkage"},
        &motor_kv_rpm_V);
    a->visit(FieldInfo{"motor.thermal_capacity_J_K", "J/K", 0.1f, 1e5f, false,
                       "winding thermal capacity (thermal model)"},
             &motor_thermal_capacity_J_K);
    a->visit(FieldInfo{"motor.thermal_resistance_K_W", "K/W", 0.01f, 1e3f, false,
                       "winding-to-ambient thermal resistance (thermal model)"},
             &motor_thermal_resistance_K_W);
    a->visit(FieldInfo{"motor.ambient_C", "C", -40.0f, 100.0f, false,
                       "ambient temperature the thermal model starts from"},
             &motor_ambient_C);
  }
};

enum class ConfigSetResult : std::uint8_t { kOk, kUnknownKey, kOutOfRange };

namespace detail {

inline bool in_range(const FieldInfo& f, float v) {
  if (std::isnan(v)) return f.nan_allowed;
  if (f.min_or_max_only) return v == f.min || v == f.max;
  return v >= f.min && v <= f.max;
}

struct SetVisitor {
  const char* key;
  float value;
  ConfigSetResult result = ConfigSetResult::kUnknownKey;
  bool match(const FieldInfo& f) {
    if (result != ConfigSetResult::kUnknownKey || std::strcmp(f.key, key) != 0) return false;
    if (!in_range(f, value)) {
      result = ConfigSetResult::kOutOfRange;
      return false;
    }
    result = ConfigSetResult::kOk;
    return true;
  }
  void visit(const FieldInfo& f, float* v) {
    if (match(f)) *v = value;
  }
  void visit(const FieldInfo& f, double* v) {
    if (match(f)) *v = static_cast<double>(value);
  }
  void visit(const FieldInfo& f, bool* v) {
    if (value != 0.0f && value != 1.0f && std::strcmp(f.key, key) == 0) {
      result = ConfigSetResult::kOutOfRange;
      return;
    }
    if (match(f)) *v = value != 0.0f;
  }
  void visit(const FieldInfo& f, std::int32_t* v) {
    if (value != std::floor(value) && std::strcmp(f.key, key) == 0) {
      result = ConfigSetResult::kOutOfRange;
      return;
    }
    if (match(f)) *v = static_cast<std::int32_t>(value);
  }
  void visit(const FieldInfo& f, std::uint32_t* v) {
    if (value != std::floor(value) && std::strcmp(f.key, key) == 0) {
      result = ConfigSetResult::kOutOfRange;
      return;
    }
    if (match(f)) *v = static_cast<std::uint32_t>(value);
  }
};

struct GetVisitor {
  const char* key;
  std::optional<float> value;
  template <typename V>
  void visit(const FieldInfo& f, V* v) {
    if (!value && std::strcmp(f.key, key) == 0) value = static_cast<float>(*v);
  }
};

}  // namespace detail

// Not RT. Sets one field by its key after checking the schema's range; the config is unchanged otherwise.
template <typename T>
[[nodiscard]] ConfigSetResult config_set(ServoConfig<T>& cfg, const char* key, float value) {
  detail::SetVisitor v{key, value};
  cfg.serialize(&v);
  return v.result;
}

// Not RT. The field's value as float, or empty for an unknown key.
template <typename T>
[[nodiscard]] std::optional<float> config_get(const ServoConfig<T>& cfg, const char* key) {
  detail::GetVisitor v{key, std::nullopt};
  const_cast<ServoConfig<T>&>(cfg).serialize(&v);  // the visitor only reads
  return v.value;
}

namespace detail {
template <class F>
struct EnumerateVisitor {
  F* f;
  template <typename X>
  void visit(const FieldInfo& info, X* x) {
    (*f)(info, static_cast<float>(*x));
  }
};
}  // namespace detail

// Not RT. Calls f(FieldInfo, float value) for every field, in schema order (conf enumerate).
template <typename T, class F>
void config_enumerate(const ServoConfig<T>& cfg, F&& f) {
  detail::EnumerateVisitor<std::remove_reference_t<F>> v{&f};
  const_cast<ServoConfig<T>&>(cfg).serialize(&v);  // the visitor only reads
}

// Not RT. Every field inside its range (the whole struct, e.g. after loading it from flash).
template <typename T>
[[nodiscard]] bool config_in_range(const ServoConfig<T>& cfg) {
  bool ok = true;
  config_enumerate(cfg, [&](const FieldInfo& f, float v) { ok = ok && detail::in_range(f, v); });
  return ok;
}

}  // namespace focrt::fw
