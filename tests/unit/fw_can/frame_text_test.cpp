#include "focrt/fw/can/host/frame_text.hpp"

#include <gtest/gtest.h>

#include "fw_can_test_util.hpp"

using namespace focrt::fw::can::host;

TEST(FwCanFrameText, ParsesACandumpLogLine) {
  const auto p = parse_input_line("(1700000000.250000) can1 00008001##1010000", 1);
  ASSERT_TRUE(p.line) << p.error.to_string();
  EXPECT_EQ(p.line->kind, InputLine::Kind::kFrame);
  EXPECT_EQ(p.line->style, LineStyle::kCandump);
  EXPECT_EQ(p.line->time_us, 1700000000250000);
  EXPECT_EQ(p.line->interface, "can1");
  EXPECT_EQ(p.line->frame.id, 0x8001u);
  EXPECT_TRUE(p.line->frame.fd);
  EXPECT_TRUE(p.line->frame.brs);
  ASSERT_EQ(p.line->frame.len, 3);
  EXPECT_EQ(p.line->frame.data[2], 0x00);
}

TEST(FwCanFrameText, ParsesTheCansendForm) {
  const auto p = parse_input_line("00008001##0010000", 4);
  ASSERT_TRUE(p.line) << p.error.to_string();
  EXPECT_EQ(p.line->style, LineStyle::kCansend);
  EXPECT_EQ(p.line->frame.id, 0x8001u);
  EXPECT_FALSE(p.line->frame.brs);
}

TEST(FwCanFrameText, BlankCommentAndWaitLines) {
  EXPECT_EQ(parse_input_line("   ", 1).line->kind, InputLine::Kind::kNothing);
  EXPECT_EQ(parse_input_line("# a comment", 1).line->kind, InputLine::Kind::kNothing);
  const auto w = parse_input_line("wait 0.25", 1);
  ASSERT_TRUE(w.line);
  EXPECT_EQ(w.line->kind, InputLine::Kind::kWait);
  EXPECT_DOUBLE_EQ(w.line->wait_s, 0.25);
}

TEST(FwCanFrameText, ErrorsNameTheLineAndTheField) {
  auto e = parse_input_line("000080g1##10100", 7);
  ASSERT_FALSE(e.line);
  EXPECT_EQ(e.error.line, 7u);
  EXPECT_EQ(e.error.field, "id");
  e = parse_input_line("00008001##1010", 8);
  ASSERT_FALSE(e.line);
  EXPECT_EQ(e.error.field, "data");
  e = parse_input_line("can send 8001 0100", 10);  // fdcanusb lines are the adapter's (fdcanusb.hpp)
  EXPECT_EQ(e.error.field, "command");
  e = parse_input_line("wait soon", 11);
  EXPECT_EQ(e.error.field, "seconds");
  e = parse_input_line("(1.000000) can0 00008001##1zz", 12);
  ASSERT_FALSE(e.line);
  EXPECT_EQ(e.error.line, 12u);
  EXPECT_EQ(e.error.field, "data");
  EXPECT_NE(e.error.to_string().find("line 12: data: "), std::string::npos);
}

TEST(FwCanFrameText, FormatsRepliesInTheInputStyle) {
  constexpr std::uint8_t kPayload[] = {0x21, 0x00, 0x0a};
  const focrt::can::Frame f = fwcan_test::frame_of(0x100, kPayload);  // standard id, FD with bit-rate switch
  const std::string candump = format_frame_line(LineStyle::kCandump, f, 1500000, "can0");
  // can-utils prints ten-digit seconds and upper-case hex.
  EXPECT_EQ(candump, "(0000000001.500000) can0 100##121000A");
  EXPECT_EQ(format_frame_line(LineStyle::kCansend, f, 1500000, "can0"), "100##121000A");
}
