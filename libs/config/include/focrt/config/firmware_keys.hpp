// The firmware configuration keys a deployment may set per motor (`motors[].firmware:`), named as the FOC
// reference (the seed) and the firmware's config table (firmware/app/include/focrt/fw/config.hpp) name them,
// with the firmware's units and ranges. The deployment keeps them as a validated key → number map; the
// supervisor pushes them over the diagnostic channel (`conf set KEY VALUE`) and reads them back. A test
// cross-checks this list against the firmware's table, so the host can never accept a key the firmware
// does not know. Host-only; values are numbers (booleans as 0/1, NaN allowed only where noted).
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace focrt::config {

struct FirmwareKey {
  std::string_view key;
  std::string_view unit;
  double min;
  double max;
  bool nan_allowed = false;  // NaN = "not set" (e.g. gains derived from the bandwidth)
  bool integer = false;      // must be a whole number (booleans, counts, modes)
};

inline constexpr double kFirmwareInf = 1e300;  // "no upper bound" in the table below

inline constexpr std::array<FirmwareKey, 41> kFirmwareKeys{{
    {"servo.pwm_rate_hz", "Hz", 15000, 60000},
    {"servo.current_bw_hz", "Hz", 10, 5000},
    {"servo.pid_dq.kp", "V/A", 0, 1000, true},
    {"servo.pid_dq.ki", "V/(A s)", 0, 1e7, true},
    {"servo.pid_position.kp", "N m/rev", 0, 1e5},
    {"servo.pid_position.ki", "N m/(rev s)", 0, 1e6},
    {"servo.pid_position.kd", "N m s/rev", 0, 1e3},
    {"servo.pid_position.ilimit", "N m", 0, 100},
    {"servo.max_current_A", "A", 0, 500},
    {"servo.peak_current_A", "A", 0, 500},
    {"servo.peak_time_s", "s", 0, 60},
    {"servo.overcurrent_trip_ratio", "", 1.2, 1.3},
    {"servo.derate_temperature", "C", -40, 200},
    {"servo.fault_temperature", "C", -40, 200},
    {"servo.default_timeout_s", "s", 0, 100, true},
    {"servo.timeout_mode", "mode", 0, 12, false, true},
    {"servo.max_voltage", "V", 5, 100},
    {"servo.min_voltage", "V", 0, 100},
    {"servo.max_voltage_ratio", "", 0.1, 1.0},
    {"servo.max_velocity", "rev/s", 0, 1e4},
    {"servo.default_velocity_limit", "rev/s", 0, kFirmwareInf, true},
    {"servo.default_accel_limit", "rev/s^2", 0, kFirmwareInf, true},
    {"servo.flux_brake_min_voltage", "V", 0, 100},
    {"servo.flux_brake_resistance_ohm", "ohm", 0.001, 100},
    {"servo.fw_enable", "bool", 0, 1, false, true},
    {"servo.fw_threshold", "", 0.5, 1.0},
    {"servo.fw_gain_A_s", "A/s", 0, 1e7},
    {"servo.fw_max_id_A", "A", 0, 500},
    {"servo.delay_comp_periods", "periods", 0, 3},
    {"encoder.cpr", "counts", 16, 16777216, false, true},
    {"encoder.pll_filter_hz", "Hz", 10, 5000},
    {"encoder.offset_rev", "rev", 0, 1},
    {"encoder.max_speed_rev_s", "rev/s", 1, 2000},
    {"motor.poles", "", 2, 100, false, true},
    {"motor.invert", "bool", 0, 1, false, true},
    {"motor.resistance_ohm", "ohm", 1e-4, 100},
    {"motor.inductance_H", "H", 1e-7, 1},
    {"motor.Kv", "rpm/V", 1, 1e5},
    {"motor.thermal_capacity_J_K", "J/K", 0.1, 1e5},
    {"motor.thermal_resistance_K_W", "K/W", 0.01, 1e3},
    {"motor.ambient_C", "C", -40, 100},
}};

constexpr std::optional<FirmwareKey> find_firmware_key(std::string_view key) {
  for (const FirmwareKey& k : kFirmwareKeys) {
    if (k.key == key) return k;
  }
  return std::nullopt;
}

// A motor's firmware settings from the deployment: only keys of kFirmwareKeys, each within its range.
struct FirmwareConfig {
  std::map<std::string, double> values;  // ordered, so pushes and read-backs are deterministic
};

}  // namespace focrt::config
