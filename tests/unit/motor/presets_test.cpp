// The preset table: each name makes the motor class docs/motor-model.md describes under it, the old
// focrt-fw-sim spellings and near misses find nothing, and the float table matches the double one.
#include "focrt/motor/presets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fm = focrt::motor;

namespace {

// KV on line-line peak back-EMF from the preset's p and lambda (docs/conventions.md), computed here.
double kv_of(const fm::MotorParams<double>& p) {
  return 60.0 / (2.0 * std::numbers::pi * std::sqrt(3.0) * p.pole_pairs * p.flux_linkage_Wb);
}

fm::MotorParams<double> made(const char* name) {
  const fm::MotorPreset<double>* p = fm::find_motor_preset<double>(name);
  EXPECT_NE(p, nullptr) << name;
  return p != nullptr ? p->make() : fm::MotorParams<double>{};
}

}  // namespace

TEST(MotorPresets, EachNameMakesItsMotorClass) {
  // docs/motor-model.md: X4114 class 11 pole pairs, KV 340, 31 A continuous, 24 V.
  const auto x = made("x4114_class");
  EXPECT_EQ(x.pole_pairs, 11);
  EXPECT_NEAR(kv_of(x), 340.0, 1e-9);
  EXPECT_DOUBLE_EQ(x.continuous_current_A, 31.0);
  // 4822 class: 11 pole pairs, KV 90, 11 A continuous / 15 A peak.
  const auto g = made("gimbal_4822_class");
  EXPECT_EQ(g.pole_pairs, 11);
  EXPECT_NEAR(kv_of(g), 90.0, 1e-9);
  EXPECT_DOUBLE_EQ(g.continuous_current_A, 11.0);
  EXPECT_DOUBLE_EQ(g.peak_current_A, 15.0);
  // IPM servo: 4 pole pairs, salient (Lq = 2 Ld), 48 V bus.
  const auto s = made("ipm_servo_class");
  EXPECT_EQ(s.pole_pairs, 4);
  EXPECT_DOUBLE_EQ(s.lq_H, 2.0 * s.ld_H);
  EXPECT_DOUBLE_EQ(s.nominal_bus_V, 48.0);
}

TEST(MotorPresets, FirstIsTheX4114Default) {
  EXPECT_STREQ(fm::kMotorPresets<double>[0].name, "x4114_class");
  EXPECT_STREQ(fm::kMotorPresets<float>[0].name, "x4114_class");
}

TEST(MotorPresets, UnknownAndOldSpellingsFindNothing) {
  for (const char* name : {"x4114", "gimbal4822", "ipm", "", "x4114_clas", "x4114_classX", "X4114_CLASS"})
    EXPECT_EQ(fm::find_motor_preset<double>(name), nullptr) << "'" << name << "'";
  EXPECT_EQ(fm::find_motor_preset<double>(nullptr), nullptr);
}

TEST(MotorPresets, LookupIsConstexpr) {
  static_assert(fm::find_motor_preset<double>("ipm_servo_class") == &fm::kMotorPresets<double>[2]);
  static_assert(fm::find_motor_preset<float>("gimbal4822") == nullptr);
  SUCCEED();
}

TEST(MotorPresets, FloatTableMakesTheSameMotorsInFloat) {
  for (const auto& pd : fm::kMotorPresets<double>) {
    const fm::MotorPreset<float>* pf = fm::find_motor_preset<float>(pd.name);
    ASSERT_NE(pf, nullptr) << pd.name;
    const auto d = pd.make();
    const auto f = pf->make();
    EXPECT_EQ(f.pole_pairs, d.pole_pairs) << pd.name;
    EXPECT_NEAR(static_cast<double>(f.flux_linkage_Wb), d.flux_linkage_Wb, 1e-6 * d.flux_linkage_Wb)
        << pd.name;
    EXPECT_NEAR(static_cast<double>(f.resistance_ohm), d.resistance_ohm, 1e-6 * d.resistance_ohm) << pd.name;
    EXPECT_NEAR(static_cast<double>(f.continuous_current_A), d.continuous_current_A,
                1e-6 * d.continuous_current_A)
        << pd.name;
  }
}
