#include "focrt/fw/config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "focrt/fw/derived.hpp"

namespace focrt::fw {
namespace {

TEST(ServoConfig, EveryFieldHasAUniqueKeyAndItsDefaultIsInRange) {
  ServoConfig<float> c;
  std::set<std::string> keys;
  config_enumerate(c, [&](const FieldInfo& f, float v) {
    EXPECT_TRUE(keys.insert(f.key).second) << "duplicate key " << f.key;
    EXPECT_TRUE(std::isnan(v) ? f.nan_allowed : (v >= f.min && v <= f.max)) << f.key << " default " << v;
  });
  EXPECT_GT(keys.size(), 30u);
}

// Records where each visited field lives, to prove serialize() visits every data member.
struct Extent {
  const char* base;
  std::vector<std::pair<size_t, size_t>> spans;
  template <typename X>
  void visit(const FieldInfo&, X* x) {
    spans.emplace_back(size_t(reinterpret_cast<const char*>(x) - base), sizeof(X));
  }
};

TEST(ServoConfig, SerializeVisitsEveryDataMember) {
  ServoConfig<float> c;
  Extent e{reinterpret_cast<const char*>(&c), {}};
  c.serialize(&e);
  std::sort(e.spans.begin(), e.spans.end());
  size_t end = 0;
  for (const auto& [off, size] : e.spans) {
    EXPECT_LT(off - end, alignof(float)) << "unvisited bytes before offset " << off;  // only padding allowed
    end = off + size;
  }
  EXPECT_LT(sizeof(c) - end, alignof(float));
}

TEST(ServoConfig, SeedAndMoteusKeysExist) {
  ServoConfig<float> c;
  for (const char* k :
       {"servo.pid_dq.kp", "servo.pid_dq.ki", "servo.pid_position.kp", "servo.pid_position.ki",
        "servo.pid_position.kd", "servo.max_current_A", "servo.derate_temperature", "servo.fault_temperature",
        "servo.default_timeout_s", "servo.pwm_rate_hz", "servo.max_voltage", "servo.max_velocity",
        "servo.flux_brake_min_voltage", "servo.field_weakening_enable", "motor.invert", "motor.poles",
        "motor.resistance_ohm", "motor.inductance_H", "motor.Kv"}) {
    EXPECT_TRUE(config_get(c, k).has_value()) << k;
  }
}

TEST(ServoConfig, SetByKeyChangesOnlyThatField) {
  ServoConfig<float> c;
  ASSERT_EQ(config_set(c, "servo.pid_position.kp", 42.0f), ConfigSetResult::kOk);
  EXPECT_FLOAT_EQ(c.pid_position_kp_Nm_rev, 42.0f);
  EXPECT_FLOAT_EQ(*config_get(c, "servo.pid_position.kp"), 42.0f);
  const ServoConfig<float> d;
  config_enumerate(c, [&](const FieldInfo& f, float v) {
    if (std::string(f.key) == "servo.pid_position.kp") return;
    const float dv = *config_get(d, f.key);
    EXPECT_TRUE(v == dv || (std::isnan(v) && std::isnan(dv))) << f.key << " changed";
  });
}

TEST(ServoConfig, SetRejectsOutOfRangeUnknownAndNonIntegral) {
  ServoConfig<float> c;
  EXPECT_EQ(config_set(c, "servo.pwm_rate_hz", 80000.0f), ConfigSetResult::kOutOfRange);
  EXPECT_FLOAT_EQ(c.pwm_rate_Hz, 40000.0f);
  EXPECT_EQ(config_set(c, "servo.no_such_key", 1.0f), ConfigSetResult::kUnknownKey);
  EXPECT_EQ(config_set(c, "motor.poles", 14.5f), ConfigSetResult::kOutOfRange);
  EXPECT_EQ(config_set(c, "motor.invert", 2.0f), ConfigSetResult::kOutOfRange);
  EXPECT_EQ(config_set(c, "servo.pid_position.kp", NAN), ConfigSetResult::kOutOfRange);
  EXPECT_EQ(config_set(c, "servo.pid_dq.kp", NAN), ConfigSetResult::kOk);  // NaN = from bandwidth
  EXPECT_EQ(config_set(c, "motor.invert", 1.0f), ConfigSetResult::kOk);
  EXPECT_TRUE(c.motor_invert);
}

// servo.timeout_mode has two values that work, 0 (freewheel) and 12 (damping); nothing between is taken.
TEST(ServoConfig, TimeoutModeTakesOnlyZeroOrTwelve) {
  ServoConfig<float> c;
  for (const float v : {1.0f, 5.0f, 10.0f, 11.0f, -1.0f, 13.0f}) {
    EXPECT_EQ(config_set(c, "servo.timeout_mode", v), ConfigSetResult::kOutOfRange) << v;
  }
  EXPECT_EQ(c.timeout_mode, 12);
  EXPECT_EQ(config_set(c, "servo.timeout_mode", 0.0f), ConfigSetResult::kOk);
  EXPECT_EQ(c.timeout_mode, 0);
  EXPECT_EQ(config_set(c, "servo.timeout_mode", 12.0f), ConfigSetResult::kOk);
  EXPECT_EQ(c.timeout_mode, 12);
}

TEST(DerivedParams, CurrentGainsFromBandwidthCancelThePlantPole) {
  ServoConfig<double> c;
  auto d = derive(c);
  ASSERT_TRUE(d.has_value());
  // Pole-zero cancellation: ki/kp = R/L whatever the bandwidth correction.
  EXPECT_NEAR(d->current_loop.ki_q / d->current_loop.kp_q, c.motor_resistance_ohm / c.motor_inductance_H,
              1e-6);
  // The sampled-loop design lowers kp below the continuous-time 2π·bw·L (the delay raises the bandwidth).
  EXPECT_LT(d->current_loop.kp_q, 2 * M_PI * c.current_bw_Hz * c.motor_inductance_H);
  EXPECT_GT(d->current_loop.kp_q, 0.5 * 2 * M_PI * c.current_bw_Hz * c.motor_inductance_H);
}

TEST(DerivedParams, ExplicitGainsOverrideTheBandwidthDesign) {
  ServoConfig<double> c;
  c.pid_dq_kp_V_A = 0.3;
  c.pid_dq_ki_V_A_s = 250.0;
  auto d = derive(c);
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(d->current_loop.kp_d, 0.3);
  EXPECT_DOUBLE_EQ(d->current_loop.ki_q, 250.0);
}

TEST(DerivedParams, TorqueConstantFollowsKvAndPoles) {
  ServoConfig<double> c;
  c.motor_kv_rpm_V = 100.0;
  c.motor_poles = 14;
  auto d = derive(c);
  ASSERT_TRUE(d);
  // conventions.md: Kt_q = (√3/2)·60/(2π·KV), independent of the pole count.
  EXPECT_NEAR(d->kt_Nm_A, std::sqrt(3.0) / 2 * 60 / (2 * M_PI * 100.0), 1e-9);
  EXPECT_EQ(d->pole_pairs, 7);
}

TEST(DerivedParams, InconsistentConfigurationsAreRejected) {
  ServoConfig<float> c;
  c.fault_temperature_C = 40.0f;  // below derate (50)
  EXPECT_FALSE(derive(c));
  c = {};
  c.min_voltage_V = 50.0f;  // above max (46)
  EXPECT_FALSE(derive(c));
  c = {};
  c.peak_current_A = 5.0f;  // below continuous
  EXPECT_FALSE(derive(c));
  c = {};
  c.motor_poles = 7;
  EXPECT_FALSE(derive(c));
  c = {};
  c.timeout_mode = 5;
  EXPECT_FALSE(derive(c));
  EXPECT_TRUE(derive(ServoConfig<float>{}));
}

TEST(DerivedParams, OvercurrentTripIsTwentyToThirtyPercentAboveTheLimit) {
  ServoConfig<float> c;
  auto d = derive(c);
  ASSERT_TRUE(d);
  EXPECT_GE(d->trip_A, 1.2f * c.peak_current_A);
  EXPECT_LE(d->trip_A, 1.3f * c.peak_current_A);
}

}  // namespace
}  // namespace focrt::fw
