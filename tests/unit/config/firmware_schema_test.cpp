// The host's firmware-key table is the firmware's own schema: every key, unit, range, NaN rule and type
// fw::ServoConfig::serialize() declares, the defaults of a default-constructed fw::ServoConfig, and exactly
// the values the firmware's own `conf set` check (fw::config_set) accepts. A deployment's firmware section
// is read into typed fields, and a value the firmware would refuse is an error naming file, line and key.
#include "focrt/config/firmware_schema.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "config_test_util.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/fw/config.hpp"

namespace focrt::config {
namespace {

// Evaluated by the compiler: the table is built at compile time.
static_assert(kFirmwareKeyCount > 30);
static_assert(firmware_key_index("servo.pwm_rate_hz") == 0);
static_assert(kFirmwareKeys[firmware_key_index("servo.pwm_rate_hz")].max == 60000.0f);
static_assert(kFirmwareKeys[firmware_key_index("servo.pwm_rate_hz")].default_value == 40000.0);
static_assert(firmware_key_index("servo.warp_drive") == kFirmwareKeyCount);

// What serialize() declares, collected from the float instantiation the MCU runs (the table is built from
// the double one), field by field with the C++ type of the member.
struct Declared {
  std::string key, unit, doc;
  float min, max;
  bool nan_allowed;
  FirmwareKeyType type;
};
struct Collector {
  std::vector<Declared> fields;
  template <class V>
  void visit(const fw::FieldInfo& f, V*) {
    FirmwareKeyType t = FirmwareKeyType::kNumber;
    if constexpr (std::is_same_v<V, bool>) {
      t = FirmwareKeyType::kBool;
    } else if constexpr (std::is_integral_v<V>) {
      t = FirmwareKeyType::kInteger;
    }
    fields.push_back(Declared{f.key, f.unit, f.doc, f.min, f.max, f.nan_allowed, t});
  }
};

TEST(FirmwareSchema, TableIsWhatTheFirmwaresVisitorDeclaresInItsOrder) {
  fw::ServoConfig<float> cfg;
  Collector c;
  cfg.serialize(&c);
  ASSERT_EQ(c.fields.size(), kFirmwareKeys.size());
  for (std::size_t i = 0; i < c.fields.size(); ++i) {
    const Declared& f = c.fields[i];
    const FirmwareKey& k = kFirmwareKeys[i];
    EXPECT_EQ(k.key, f.key) << i;
    EXPECT_EQ(k.unit, f.unit) << f.key;
    EXPECT_EQ(k.doc, f.doc) << f.key;
    EXPECT_EQ(k.min, f.min) << f.key;
    EXPECT_EQ(k.max, f.max) << f.key;
    EXPECT_EQ(k.nan_allowed, f.nan_allowed) << f.key;
    EXPECT_EQ(k.type, f.type) << f.key;
    EXPECT_FALSE(k.doc.empty()) << f.key << " has no documentation line";
    EXPECT_EQ(firmware_key_index(f.key), i) << f.key;
  }
}

TEST(FirmwareSchema, TypesAreTheFirmwareMembersTypes) {
  EXPECT_EQ(find_firmware_key("servo.field_weakening_enable")->type, FirmwareKeyType::kBool);
  EXPECT_EQ(find_firmware_key("motor.invert")->type, FirmwareKeyType::kBool);
  EXPECT_EQ(find_firmware_key("servo.timeout_mode")->type, FirmwareKeyType::kInteger);
  EXPECT_EQ(find_firmware_key("encoder.cpr")->type, FirmwareKeyType::kInteger);
  EXPECT_EQ(find_firmware_key("motor.poles")->type, FirmwareKeyType::kInteger);
  EXPECT_EQ(find_firmware_key("servo.max_current_A")->type, FirmwareKeyType::kNumber);
  EXPECT_EQ(find_firmware_key("motor.Kv")->type, FirmwareKeyType::kNumber);
}

// Each default against the member of a default-constructed ServoConfig, read by name (not by the visitor).
TEST(FirmwareSchema, DefaultsAreADefaultConstructedServoConfigsFields) {
  const fw::ServoConfig<double> c{};
  const std::vector<std::pair<const char*, double>> members = {
      {"servo.pwm_rate_hz", c.pwm_rate_Hz},
      {"servo.current_bw_hz", c.current_bw_Hz},
      {"servo.pid_dq.kp", c.pid_dq_kp_V_A},
      {"servo.pid_dq.ki", c.pid_dq_ki_V_A_s},
      {"servo.pid_position.kp", c.pid_position_kp_Nm_rev},
      {"servo.pid_position.ki", c.pid_position_ki_Nm_rev_s},
      {"servo.pid_position.kd", c.pid_position_kd_Nm_s_rev},
      {"servo.pid_position.ilimit", c.pid_position_ilimit_Nm},
      {"servo.max_current_A", c.max_current_A},
      {"servo.peak_current_A", c.peak_current_A},
      {"servo.peak_time_s", c.peak_time_s},
      {"servo.overcurrent_trip_ratio", c.overcurrent_trip_ratio},
      {"servo.derate_temperature", c.derate_temperature_C},
      {"servo.fault_temperature", c.fault_temperature_C},
      {"servo.default_timeout_s", c.default_timeout_s},
      {"servo.timeout_mode", c.timeout_mode},
      {"servo.max_voltage", c.max_voltage_V},
      {"servo.min_voltage", c.min_voltage_V},
      {"servo.max_voltage_ratio", c.max_voltage_ratio},
      {"servo.max_velocity", c.max_velocity_rev_s},
      {"servo.default_velocity_limit", c.default_velocity_limit_rev_s},
      {"servo.default_accel_limit", c.default_accel_limit_rev_s2},
      {"servo.flux_brake_min_voltage", c.flux_brake_min_voltage_V},
      {"servo.flux_brake_resistance_ohm", c.flux_brake_resistance_ohm},
      {"servo.field_weakening_enable", c.field_weakening_enable ? 1.0 : 0.0},
      {"servo.field_weakening_threshold", c.field_weakening_threshold},
      {"servo.field_weakening_gain_A_s", c.field_weakening_gain_A_s},
      {"servo.field_weakening_max_id_A", c.field_weakening_max_id_A},
      {"servo.delay_comp_periods", c.delay_comp_periods},
      {"encoder.cpr", c.encoder_cpr},
      {"encoder.pll_filter_hz", c.encoder_pll_filter_Hz},
      {"encoder.offset_rev", c.encoder_offset_rev},
      {"encoder.max_speed_rev_s", c.encoder_max_speed_rev_s},
      {"motor.poles", c.motor_poles},
      {"motor.invert", c.motor_invert ? 1.0 : 0.0},
      {"motor.resistance_ohm", c.motor_resistance_ohm},
      {"motor.inductance_H", c.motor_inductance_H},
      {"motor.Kv", c.motor_kv_rpm_V},
      {"motor.thermal_capacity_J_K", c.motor_thermal_capacity_J_K},
      {"motor.thermal_resistance_K_W", c.motor_thermal_resistance_K_W},
      {"motor.ambient_C", c.motor_ambient_C},
  };
  EXPECT_EQ(members.size(), kFirmwareKeys.size()) << "a firmware field is missing from this list";
  std::set<std::string> seen;
  for (const auto& [key, value] : members) {
    const FirmwareKey* k = find_firmware_key(key);
    ASSERT_NE(k, nullptr) << key;
    EXPECT_TRUE(seen.insert(key).second) << key;
    if (std::isnan(value)) {
      EXPECT_TRUE(std::isnan(k->default_value)) << key;
    } else {
      EXPECT_EQ(k->default_value, value) << key;
    }
  }
  // The firmware's documented defaults of a few (docs/firmware.md): NaN gains, 40 kHz, damping on timeout.
  EXPECT_TRUE(std::isnan(find_firmware_key("servo.pid_dq.kp")->default_value));
  EXPECT_EQ(find_firmware_key("servo.pwm_rate_hz")->default_value, 40000.0);
  EXPECT_EQ(find_firmware_key("servo.timeout_mode")->default_value, 12.0);
}

// firmware_accepts() against the firmware's own field check (fw::config_set on the MCU's float config)
// over values at, inside and beyond every key's bounds, fractions, NaN and infinities.
TEST(FirmwareSchema, AcceptsExactlyWhatTheFirmwaresConfSetAccepts) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int checked = 0;
  for (const FirmwareKey& k : kFirmwareKeys) {
    const double lo = static_cast<double>(k.min), hi = static_cast<double>(k.max);
    std::vector<double> values = {
        lo,       hi,  lo - 1.0, hi + 1.0, 0.5 * (lo + hi),
        lo + 0.5, 0.0, 1.0,      -1.0,     2.0,
        12.0,     1.5, kInf,     -kInf,    std::numeric_limits<double>::quiet_NaN()};
    if (std::isfinite(hi)) {
      values.push_back(std::nextafter(hi, kInf));
      values.push_back(hi * (1.0 + 1e-9));  // rounds to the bound in float: the firmware accepts it
    }
    values.push_back(std::nextafter(lo, -kInf));
    for (double v : values) {
      if (std::isfinite(v) && std::fabs(v) > 3e38) continue;  // beyond float: not a value anyone sends
      fw::ServoConfig<float> cfg;
      const bool firmware_ok =
          fw::config_set(cfg, std::string(k.key).c_str(), static_cast<float>(v)) == fw::ConfigSetResult::kOk;
      EXPECT_EQ(firmware_accepts(k, v), firmware_ok) << k.key << " = " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(FirmwareSchema, SetStoresTypedValuesOnceInOrder) {
  FirmwareConfig c;
  EXPECT_TRUE(c.empty());
  c.set(firmware_key_index("encoder.cpr"), 4096.0);
  c.set(firmware_key_index("motor.invert"), 1.0);
  c.set(firmware_key_index("servo.pid_dq.kp"), std::numeric_limits<double>::quiet_NaN());
  c.set(firmware_key_index("encoder.cpr"), 8192.0);  // set again: new value, same place
  c.set(kFirmwareKeyCount, 1.0);                     // not a key: ignored
  EXPECT_EQ(c.values.encoder_cpr, 8192u);
  EXPECT_TRUE(c.values.motor_invert);
  EXPECT_TRUE(std::isnan(c.values.pid_dq_kp_V_A));
  EXPECT_EQ(c.values.motor_poles, fw::ServoConfig<double>{}.motor_poles);
  const auto s = c.settings();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].key->key, "encoder.cpr");
  EXPECT_EQ(s[0].value, 8192.0);
  EXPECT_EQ(s[1].key->key, "motor.invert");
  EXPECT_EQ(s[1].value, 1.0);
  EXPECT_EQ(s[2].key->key, "servo.pid_dq.kp");
  EXPECT_TRUE(std::isnan(s[2].value));
}

// ---- the deployment's firmware section
const std::string kDeployment = test::kDeploymentHead + "    firmware:\n";
using test::where;

TEST(FirmwareSchema, ValuesTheFirmwareRefusesAreErrorsWithFileLineAndKey) {
  const std::string text = kDeployment +
                           "      servo.max_voltage_ratio: 0.09\n"
                           "      servo.timeout_mode: 1.5\n"
                           "      motor.invert: 2\n"
                           "      servo.max_current_A: .nan\n"
                           "      servo.default_velocity_limit: -1\n"
                           "      encoder.cpr: 8\n"
                           "      motor.poles: many\n";
  const auto d = load_deployment_from_string(text, "fw.yaml");
  ASSERT_FALSE(d.ok());
  const std::string p = ": motors[0].firmware.";
  const std::string expected =
      "fw.yaml:" + where(text, "0.09") + p + "servo.max_voltage_ratio: 0.09 is outside 0.1 .. 1\n" +
      "fw.yaml:" + where(text, "1.5") + p + "servo.timeout_mode: expected a whole number, got 1.5\n" +
      "fw.yaml:" + where(text, "2\n") + p + "motor.invert: expected true or false (or 0, 1), got 2\n" +
      "fw.yaml:" + where(text, ".nan") + p + "servo.max_current_A: NaN is not allowed for this key\n" +
      "fw.yaml:" + where(text, "-1") + p +
      "servo.default_velocity_limit: -1 rev/s is outside 0 .. inf rev/s\n" + "fw.yaml:" + where(text, "8\n") +
      p + "encoder.cpr: 8 counts is outside 16 .. 16777216 counts\n" + "fw.yaml:" + where(text, "many") + p +
      "motor.poles: expected a number, got \"many\"";
  EXPECT_EQ(d.error(), expected);
}

// servo.timeout_mode takes 0 or 12 (the only modes the watchdog can leave the motor in): 5 is refused by the
// deployment loader, naming both values, and 0 loads.
TEST(FirmwareSchema, TimeoutModeBetweenItsTwoValuesIsAnError) {
  const std::string text = kDeployment + "      servo.timeout_mode: 5\n";
  const auto d = load_deployment_from_string(text, "fw.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error(),
            "fw.yaml:" + where(text, "5\n") +
                ": motors[0].firmware.servo.timeout_mode: 5 does not work: the firmware takes 0 or 12");
  EXPECT_TRUE(load_deployment_from_string(kDeployment + "      servo.timeout_mode: 0\n", "fw.yaml").ok());
}

TEST(FirmwareSchema, BoundsAreTheFirmwaresFloatBounds) {
  // 0.1 is below the float 0.1f the firmware compares against when read as a double; the firmware converts
  // the value to float first and accepts it, so the host must too.
  const std::string text = kDeployment +
                           "      servo.max_voltage_ratio: 0.1\n"
                           "      servo.pid_dq.kp: .nan\n"
                           "      servo.default_accel_limit: 1e30\n"
                           "      motor.invert: true\n";
  const auto d = load_deployment_from_string(text, "fw.yaml");
  ASSERT_TRUE(d.ok()) << d.error();
  const FirmwareSettings& fw = d->motors[0].firmware.values;
  EXPECT_EQ(fw.max_voltage_ratio, 0.1);
  EXPECT_TRUE(std::isnan(fw.pid_dq_kp_V_A));
  EXPECT_EQ(fw.default_accel_limit_rev_s2, 1e30);
  EXPECT_TRUE(fw.motor_invert);
  EXPECT_EQ(d->motors[0].firmware.size(), 4u);
}

TEST(FirmwareSchema, UnknownAndDuplicateKeysAreErrors) {
  const std::string text = kDeployment +
                           "      servo.warp_drive: 1\n"
                           "      servo.max_current_A: 10\n"
                           "      servo.max_current_A: 12\n";
  const auto d = load_deployment_from_string(text, "fw.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find("fw.yaml:" + where(text, "servo.warp_drive") +
                           ": motors[0].firmware.servo.warp_drive: unknown firmware key 'servo.warp_drive'"),
            std::string::npos)
      << d.error();
  EXPECT_NE(d.error().find("servo.max_current_A: duplicate key 'servo.max_current_A'"), std::string::npos)
      << d.error();
}

// ---- documentation
TEST(FirmwareSchema, MarkdownHasOneRowPerKeyWithItsTypeDefaultAndRange) {
  const std::string md = firmware_schema_markdown();
  std::size_t rows = 0;
  for (std::size_t at = md.find("\n| `"); at != std::string::npos; at = md.find("\n| `", at + 1)) ++rows;
  EXPECT_EQ(rows, kFirmwareKeys.size());
  EXPECT_NE(md.find("| `servo.pwm_rate_hz` | number | 40000 | 15000 .. 60000 | Hz | "), std::string::npos)
      << md;
  EXPECT_NE(md.find("| `servo.pid_dq.kp` | number | NaN | 0 .. 1000, or NaN | V/A | "), std::string::npos);
  EXPECT_NE(md.find("| `servo.timeout_mode` | integer | 12 | 0 or 12 | mode | "), std::string::npos);
  EXPECT_NE(md.find("| `motor.invert` | bool | false | false, true (or 0, 1) |  | "), std::string::npos);
  EXPECT_NE(md.find("| `servo.default_accel_limit` | number | NaN | >= 0, or NaN | rev/s^2 | "),
            std::string::npos);
}

TEST(FirmwareSchema, FirmwareDocCarriesTheGeneratedTable) {
  test::expect_doc_carries("firmware.md", firmware_schema_markdown(),
                           "the output of firmware_schema_markdown() (test_config_firmware_schema prints it "
                           "with --gtest_also_run_disabled_tests "
                           "--gtest_filter=*Print*)");
}

TEST(FirmwareSchema, DISABLED_PrintMarkdown) {
  std::cout << firmware_schema_markdown();
}

}  // namespace
}  // namespace focrt::config
