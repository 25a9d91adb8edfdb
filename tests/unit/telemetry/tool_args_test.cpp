// The command lines of `focrt echo|record|plot` (telemetry::parse_tool_args, on libs/cli's parser): every
// value checked, unknown options refused, exactly one positional that does not look like an option, --help
// recognised, the usage generated from the same table.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "focrt/telemetry/tools.hpp"

namespace ft = focrt::telemetry;

namespace {

bool parse(ft::Tool tool, std::vector<std::string> args, ft::ToolArgs& out, std::string& error) {
  return ft::parse_tool_args(tool, std::move(args), out, &error);
}

TEST(ToolArgs, HelpIsRecognisedAndNeverBecomesAFileName) {
  for (ft::Tool tool : {ft::Tool::kEcho, ft::Tool::kRecord, ft::Tool::kPlot}) {
    for (const char* h : {"--help", "-h"}) {
      ft::ToolArgs a;
      std::string e;
      ASSERT_TRUE(parse(tool, {h}, a, e)) << e;
      EXPECT_TRUE(a.help);
      EXPECT_TRUE(a.positional.empty());
    }
  }
}

TEST(ToolArgs, RecordTakesItsFileDurationAndDdsOptions) {
  ft::ToolArgs a;
  std::string e;
  ASSERT_TRUE(
      parse(ft::Tool::kRecord, {"run.rec", "--duration", "2.5", "--robot", "quad", "--domain", "7"}, a, e))
      << e;
  EXPECT_FALSE(a.help);
  EXPECT_EQ(a.positional, "run.rec");
  EXPECT_DOUBLE_EQ(a.duration_s, 2.5);
  EXPECT_EQ(a.robot, "quad");
  EXPECT_EQ(a.dds.domain_id, 7u);
}

TEST(ToolArgs, EchoTakesItsTopicAndCount) {
  ft::ToolArgs a;
  std::string e;
  ASSERT_TRUE(parse(ft::Tool::kEcho, {"--count", "100", "motor_states"}, a, e)) << e;
  EXPECT_EQ(a.positional, "motor_states");
  EXPECT_EQ(a.count, 100u);
  EXPECT_DOUBLE_EQ(a.duration_s, 0.0);
}

TEST(ToolArgs, PlotTakesItsFileOutAndFormat) {
  ft::ToolArgs a;
  std::string e;
  ASSERT_TRUE(parse(ft::Tool::kPlot, {"run.rec", "--out", "/tmp/x", "--format", "svg"}, a, e)) << e;
  EXPECT_EQ(a.positional, "run.rec");
  EXPECT_EQ(a.output_prefix, "/tmp/x");
  EXPECT_EQ(a.format, "svg");
}

TEST(ToolArgs, UsageListsTheToolsOwnOptionsAndTheDdsOnes) {
  const std::string echo = ft::tool_usage(ft::Tool::kEcho, "focrt echo");
  EXPECT_EQ(echo.rfind("usage: focrt echo TOPIC [--count N] [--duration S] [DDS options]\n", 0), 0u) << echo;
  for (const char* o : {"--count N", "--duration S", "--deployment FILE", "--robot NAME", "--domain N",
                        "--interface IF", "--peer ADDR", "--multicast", "--cyclone-config XML_OR_URI"}) {
    EXPECT_NE(echo.find(o), std::string::npos) << o << "\n" << echo;
  }
  const std::string plot = ft::tool_usage(ft::Tool::kPlot, "focrt-plot");
  EXPECT_NE(plot.find("--format png|svg"), std::string::npos) << plot;
  EXPECT_EQ(plot.find("--domain"), std::string::npos) << plot;
}

TEST(ToolArgs, TheFirstInterfaceReplacesTheDefaultLaterOnesAdd) {
  ft::ToolArgs a;
  std::string e;
  ASSERT_TRUE(parse(ft::Tool::kRecord, {"r.rec", "--interface", "eth0", "--interface", "eth1"}, a, e)) << e;
  EXPECT_EQ(a.dds.interfaces, (std::vector<std::string>{"eth0", "eth1"}));
}

struct BadCase {
  ft::Tool tool;
  std::vector<std::string> args;
  const char* says;  // part of the error
};

class ToolArgsBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(ToolArgsBad, IsRefusedWithAMessageNamingTheProblem) {
  ft::ToolArgs a;
  std::string e;
  EXPECT_FALSE(parse(GetParam().tool, GetParam().args, a, e));
  EXPECT_NE(e.find(GetParam().says), std::string::npos) << e;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ToolArgsBad,
    ::testing::Values(
        BadCase{ft::Tool::kRecord, {"--hepl"}, "unknown option '--hepl'"},
        BadCase{ft::Tool::kRecord, {"run.rec", "--duration", "1s"}, "--duration needs a number"},
        BadCase{ft::Tool::kRecord, {"run.rec", "--duration", "-3"}, "--duration needs a number"},
        BadCase{ft::Tool::kRecord, {"run.rec", "--duration"}, "--duration needs a number"},
        BadCase{ft::Tool::kRecord, {"run.rec", "--count", "5"}, "unknown option '--count'"},
        BadCase{ft::Tool::kEcho, {"motor_states", "--count", "-1"}, "--count needs a whole number"},
        BadCase{ft::Tool::kEcho, {"motor_states", "--count", "ten"}, "--count needs a whole number"},
        BadCase{ft::Tool::kEcho, {}, "expected one TOPIC, got 0"},
        BadCase{ft::Tool::kRecord, {"a.rec", "b.rec"}, "expected one FILE, got 2"},
        BadCase{
            ft::Tool::kPlot, {"run.rec", "--format", "jpeg"}, "--format needs one of png|svg, got 'jpeg'"},
        BadCase{ft::Tool::kPlot, {"run.rec", "--domain", "3"}, "unknown option '--domain'"},
        BadCase{ft::Tool::kRecord,
                {"run.rec", "--domain", "999"},
                "--domain needs a whole number 0 .. 232, got '999'"}));

}  // namespace
