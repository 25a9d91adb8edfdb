// Scalings are checked against the LSBs written in moteus docs/protocol/registers.md, typed here as the
// documentation states them (decimal), independently of the code's rational table.
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "focrt/protocol/registers.hpp"

namespace focrt::protocol {
namespace {

const std::map<Scaling, std::array<double, 3>> kDocumentedLsb = {
    {Scaling::kPosition, {0.01, 0.0001, 0.00001}},
    {Scaling::kVelocity, {0.1, 0.00025, 0.00001}},
    {Scaling::kAcceleration, {0.05, 0.001, 0.00001}},
    {Scaling::kTorque, {0.5, 0.01, 0.001}},
    {Scaling::kCurrent, {1.0, 0.1, 0.001}},
    {Scaling::kVoltage, {0.5, 0.1, 0.001}},
    {Scaling::kTemperature, {1.0, 0.1, 0.001}},
    {Scaling::kTime, {0.01, 0.001, 0.000001}},
    {Scaling::kPower, {10.0, 0.05, 0.0001}},
    {Scaling::kPwm, {1.0 / 127.0, 1.0 / 32767.0, 1.0 / 2147483647.0}},
    {Scaling::kInt, {1.0, 1.0, 1.0}},
};

// Register classes as registers.md describes each register.
const std::map<std::uint16_t, Scaling> kDocumentedClass = {
    {0x000, Scaling::kInt},          {0x001, Scaling::kPosition}, {0x002, Scaling::kVelocity},
    {0x003, Scaling::kTorque},       {0x004, Scaling::kCurrent},  {0x005, Scaling::kCurrent},
    {0x006, Scaling::kPosition},     {0x007, Scaling::kPower},    {0x00a, Scaling::kTemperature},
    {0x00b, Scaling::kInt},          {0x00c, Scaling::kInt},      {0x00d, Scaling::kVoltage},
    {0x00e, Scaling::kTemperature},  {0x00f, Scaling::kInt},      {0x010, Scaling::kPwm},
    {0x011, Scaling::kPwm},          {0x012, Scaling::kPwm},      {0x014, Scaling::kVoltage},
    {0x015, Scaling::kVoltage},      {0x016, Scaling::kVoltage},  {0x018, Scaling::kPwm},
    {0x019, Scaling::kVoltage},      {0x01a, Scaling::kVoltage},  {0x01b, Scaling::kVoltage},
    {0x01c, Scaling::kCurrent},      {0x01d, Scaling::kCurrent},  {0x01e, Scaling::kVelocity},
    {0x020, Scaling::kPosition},     {0x021, Scaling::kVelocity}, {0x022, Scaling::kTorque},
    {0x023, Scaling::kPwm},          {0x024, Scaling::kPwm},      {0x025, Scaling::kTorque},
    {0x026, Scaling::kPosition},     {0x027, Scaling::kTime},     {0x028, Scaling::kVelocity},
    {0x029, Scaling::kAcceleration}, {0x02a, Scaling::kVoltage},  {0x02b, Scaling::kPwm},
    {0x02c, Scaling::kCurrent},      {0x02d, Scaling::kInt},      {0x030, Scaling::kTorque},
    {0x031, Scaling::kTorque},       {0x032, Scaling::kTorque},   {0x033, Scaling::kTorque},
    {0x034, Scaling::kTorque},       {0x038, Scaling::kPosition}, {0x039, Scaling::kVelocity},
    {0x03a, Scaling::kTorque},       {0x03b, Scaling::kPosition}, {0x03c, Scaling::kVelocity},
    {0x03d, Scaling::kTorque},       {0x040, Scaling::kPosition}, {0x041, Scaling::kPosition},
    {0x042, Scaling::kTorque},       {0x043, Scaling::kPwm},      {0x044, Scaling::kPwm},
    {0x045, Scaling::kTorque},       {0x046, Scaling::kTime},     {0x047, Scaling::kPwm},
    {0x048, Scaling::kInt},          {0x050, Scaling::kPosition}, {0x051, Scaling::kVelocity},
    {0x052, Scaling::kPosition},     {0x053, Scaling::kVelocity}, {0x054, Scaling::kPosition},
    {0x055, Scaling::kVelocity},     {0x058, Scaling::kInt},      {0x100, Scaling::kInt},
    {0x101, Scaling::kInt},          {0x102, Scaling::kInt},      {0x110, Scaling::kInt},
    {0x130, Scaling::kPosition},     {0x131, Scaling::kPosition}, {0x132, Scaling::kInt},
    {0x133, Scaling::kInt},
};

constexpr std::array<ValueType, 3> kIntTypes{ValueType::kInt8, ValueType::kInt16, ValueType::kInt32};

double documented_lsb(Scaling s, ValueType t) {
  return kDocumentedLsb.at(s)[static_cast<std::size_t>(t)];
}

TEST(ProtocolRegisterMap, IsSortedAndUnique) {
  for (std::size_t i = 1; i < kRegisterMap.size(); ++i) {
    EXPECT_LT(kRegisterMap[i - 1].number, kRegisterMap[i].number);
  }
}

TEST(ProtocolRegisterMap, EveryRegisterHasTheDocumentedScalingClass) {
  EXPECT_EQ(kRegisterMap.size(), kDocumentedClass.size());
  for (const auto& [number, cls] : kDocumentedClass) {
    const RegisterInfo* r = find_register(number);
    ASSERT_NE(r, nullptr) << std::hex << number;
    EXPECT_EQ(r->scaling, cls) << std::hex << number;
  }
}

TEST(ProtocolRegisterMap, TelemetryIsReadOnlyAndCommandsAreWritable) {
  for (const std::uint16_t ro : {0x001, 0x002, 0x003, 0x004, 0x005, 0x006, 0x007, 0x00a, 0x00b, 0x00d, 0x00e,
                                 0x00f, 0x100, 0x101, 0x102}) {
    EXPECT_TRUE(find_register(ro)->readable());
    EXPECT_FALSE(find_register(ro)->writable()) << std::hex << ro;
  }
  for (std::uint16_t rw = 0x020; rw <= 0x02d; ++rw)
    EXPECT_TRUE(find_register(rw)->writable()) << std::hex << rw;
  EXPECT_TRUE(find_register(0x000)->writable());
  EXPECT_TRUE(find_register(0x01c)->writable());
  EXPECT_FALSE(find_register(0x130)->readable());  // set output nearest is write-only
}

TEST(ProtocolRegisterMap, UnknownRegistersAreNotFound) {
  EXPECT_EQ(find_register(0x008), nullptr);
  EXPECT_EQ(find_register(0x013), nullptr);
  EXPECT_EQ(find_register(0xffffffff), nullptr);
}

TEST(ProtocolScaling, RandomValuesRoundTripWithinHalfAnLsbForEveryRegisterAndIntegerType) {
  std::mt19937_64 rng(1234);
  for (const RegisterInfo& r : kRegisterMap) {
    for (const ValueType t : kIntTypes) {
      const double lsb = documented_lsb(r.scaling, t);
      const double top = static_cast<double>(type_max(t)) * lsb;
      std::uniform_real_distribution<double> dist(-top, top);
      for (int i = 0; i < 200; ++i) {
        const double x = dist(rng);
        const double back = decode_value<double>(r.scaling, encode_value<double>(r.scaling, t, x));
        ASSERT_LE(std::fabs(back - x), 0.5 * lsb * (1.0 + 1e-9) + 1e-12 * std::fabs(x))
            << r.name << " type " << static_cast<int>(t) << " x " << x;
      }
    }
  }
}

TEST(ProtocolScaling, FloatSubframesCarryTheValueUnscaled) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> dist(-1000.0, 1000.0);
  for (const RegisterInfo& r : kRegisterMap) {
    if (r.scaling == Scaling::kInt) continue;
    const double x = dist(rng);
    const Value v = encode_value<double>(r.scaling, ValueType::kFloat, x);
    EXPECT_EQ(v.real, static_cast<float>(x));
    EXPECT_EQ(decode_value<double>(r.scaling, v), static_cast<double>(static_cast<float>(x)));
  }
}

TEST(ProtocolScaling, FloatScalarRoundTripsWithinAnLsbForInt8AndInt16) {
  // The MCU scales in float: int8/int16 LSBs are far above float resolution at their ranges.
  std::mt19937 rng(5);
  for (const RegisterInfo& r : kRegisterMap) {
    for (const ValueType t : {ValueType::kInt8, ValueType::kInt16}) {
      const double lsb = documented_lsb(r.scaling, t);
      const double top = static_cast<double>(type_max(t)) * lsb;
      std::uniform_real_distribution<float> dist(static_cast<float>(-top), static_cast<float>(top));
      for (int i = 0; i < 100; ++i) {
        const float x = dist(rng);
        const float back = decode_value<float>(r.scaling, encode_value<float>(r.scaling, t, x));
        ASSERT_LE(std::fabs(static_cast<double>(back) - static_cast<double>(x)), lsb) << r.name;
      }
    }
  }
}

TEST(ProtocolScaling, KnownValuesEncodeToTheDocumentedIntegers) {
  // registers.md: int16 position 1 LSB = 0.0001 rev; int8 voltage 0.5 V; int8 power 10 W.
  EXPECT_EQ(encode_value<double>(Scaling::kPosition, ValueType::kInt16, 0.0096).integer, 96);
  EXPECT_EQ(encode_value<double>(Scaling::kVoltage, ValueType::kInt8, 12.0).integer, 24);
  EXPECT_EQ(encode_value<double>(Scaling::kPower, ValueType::kInt8, 250.0).integer, 25);
  EXPECT_EQ(encode_value<double>(Scaling::kPwm, ValueType::kInt16, 1.0).integer, 32767);
}

TEST(ProtocolScaling, NanEncodesAsTheMostNegativeIntegerAndDecodesBack) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [s, lsbs] : kDocumentedLsb) {
    if (s == Scaling::kInt) continue;
    for (const ValueType t : kIntTypes) {
      const Value v = encode_value<double>(s, t, nan);
      EXPECT_EQ(v.integer, type_min(t));
      EXPECT_TRUE(std::isnan(decode_value<double>(s, v)));
    }
    EXPECT_TRUE(std::isnan(encode_value<double>(s, ValueType::kFloat, nan).real));
  }
}

TEST(ProtocolScaling, OutOfRangeSaturatesAtMaxAndAtMinPlusOneNeverWrapping) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [s, lsbs] : kDocumentedLsb) {
    if (s == Scaling::kInt) continue;
    for (const ValueType t : kIntTypes) {
      const double lsb = documented_lsb(s, t);
      const double just_over = (static_cast<double>(type_max(t)) + 3.0) * lsb;
      EXPECT_EQ(encode_value<double>(s, t, just_over).integer, type_max(t));
      EXPECT_EQ(encode_value<double>(s, t, -just_over).integer, type_min(t) + 1);
      EXPECT_EQ(encode_value<double>(s, t, 1e300).integer, type_max(t));
      EXPECT_EQ(encode_value<double>(s, t, -1e300).integer, type_min(t) + 1);
      EXPECT_EQ(encode_value<double>(s, t, inf).integer, type_max(t));
      EXPECT_EQ(encode_value<double>(s, t, -inf).integer, type_min(t) + 1);
      EXPECT_EQ(encode_value<float>(s, t, 3.0e38f).integer, type_max(t));
      EXPECT_EQ(encode_value<float>(s, t, -3.0e38f).integer, type_min(t) + 1);
    }
  }
}

TEST(ProtocolScaling, PlainIntegersAreExactWithoutNanMeaning) {
  EXPECT_EQ(encode_value<double>(Scaling::kInt, ValueType::kInt8, 10.0).integer, 10);
  EXPECT_EQ(decode_value<double>(Scaling::kInt, Value::int8(-128)), -128.0);
  EXPECT_EQ(decode_value<double>(Scaling::kInt, Value::int32(0x010304)), 66308.0);
  EXPECT_EQ(encode_value<double>(Scaling::kInt, ValueType::kInt8, 1000.0).integer, 127);
  EXPECT_EQ(encode_value<double>(Scaling::kInt, ValueType::kInt16, std::nan("")).integer, 0);
}

}  // namespace
}  // namespace focrt::protocol
