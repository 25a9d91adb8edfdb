#include "focrt/fw/can/text.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

using focrt::fw::can::format_float;
using focrt::fw::can::parse_float;
using focrt::fw::can::split_tokens;
using focrt::fw::can::TextView;

namespace {
std::string fmt(float v) {
  std::array<char, 32> buf{};
  const std::size_t n = format_float(v, buf);
  return std::string(buf.data(), n);
}
}  // namespace

TEST(FwCanText, ParsesDecimalAndExponentForms) {
  EXPECT_EQ(*parse_float("10"), 10.0f);
  EXPECT_EQ(*parse_float("-0.25"), -0.25f);
  EXPECT_EQ(*parse_float("+3.5e2"), 350.0f);
  EXPECT_EQ(*parse_float("30e-6"), std::strtof("30e-6", nullptr));
  EXPECT_EQ(*parse_float(".5"), 0.5f);
  EXPECT_EQ(*parse_float("1."), 1.0f);
  EXPECT_TRUE(std::isnan(*parse_float("nan")));
  EXPECT_EQ(*parse_float("true"), 1.0f);
  EXPECT_EQ(*parse_float("-inf"), -INFINITY);
}

TEST(FwCanText, RejectsTrailingJunkAndEmptyNumbers) {
  EXPECT_FALSE(parse_float(""));
  EXPECT_FALSE(parse_float("1.5x"));
  EXPECT_FALSE(parse_float("-"));
  EXPECT_FALSE(parse_float("."));
  EXPECT_FALSE(parse_float("1e"));
  EXPECT_FALSE(parse_float("0x10"));
  EXPECT_FALSE(parse_float("1 2"));
}

TEST(FwCanText, FormatsShortestDecimal) {
  EXPECT_EQ(fmt(10.0f), "10");
  EXPECT_EQ(fmt(0.05f), "0.05");
  EXPECT_EQ(fmt(-1.5f), "-1.5");
  EXPECT_EQ(fmt(40000.0f), "40000");
  EXPECT_EQ(fmt(3e-5f), "0.00003");
  EXPECT_EQ(fmt(1.5e-7f), "1.5e-7");
  EXPECT_EQ(fmt(2.5e12f), "2.5e12");
  EXPECT_EQ(fmt(0.0f), "0");
  EXPECT_EQ(fmt(NAN), "nan");
  EXPECT_EQ(fmt(INFINITY), "inf");
}

TEST(FwCanText, FormatThenParseRoundTripsRandomFloatsExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> mant(1.0f, 10.0f);
  std::uniform_int_distribution<int> exp10(-12, 12);
  for (int i = 0; i < 20000; ++i) {
    const float v = mant(rng) * std::pow(10.0f, static_cast<float>(exp10(rng))) * (i % 2 ? -1.0f : 1.0f);
    const std::string s = fmt(v);
    const auto back = parse_float(TextView(s.data(), s.size()));
    ASSERT_TRUE(back) << s;
    ASSERT_EQ(*back, v) << s;
    // The C library reads the same text to the same float: the text is a correct decimal of v.
    ASSERT_EQ(std::strtof(s.c_str(), nullptr), v) << s;
  }
}

TEST(FwCanText, SplitsOnSpacesAndReportsTooManyTokens) {
  std::array<TextView, 3> tok{};
  EXPECT_EQ(split_tokens("  conf  get\tkey ", tok), 3u);
  EXPECT_TRUE(tok[0] == TextView("conf"));
  EXPECT_TRUE(tok[2] == TextView("key"));
  EXPECT_EQ(split_tokens("a b c d", tok), 4u);
}
