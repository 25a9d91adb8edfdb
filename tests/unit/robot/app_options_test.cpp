// AppOptions, the command line of every focrt process: values land where they should, and every kind of
// mistake (unknown option, missing value, not a number, out of range, not a choice, missing --deployment)
// stops the process with status 2 instead of running with a silently wrong value.
#include "focrt/robot/app_options.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace focrt::robot {
namespace {

struct Parsed {
  std::string path;
  double duration_s = 0.0;
  double fraction = 0.6;
  unsigned count = 1;
  std::string wire = "compact";
  bool verbose = false;
  std::optional<int> exit_status;
};

Parsed parse(std::vector<std::string> args) {
  Parsed p;
  AppOptions cli("focrt-test", "a test process");
  cli.add_deployment(&p.path)
      .add_duration(&p.duration_s)
      .add_double("--fraction", "F", &p.fraction, "a fraction", 0.05, 0.9)
      .add_unsigned("--count", "N", &p.count, "a count", 1, 64)
      .add_choice("--wire", {"compact", "float"}, &p.wire, "a choice")
      .add_verbose(&p.verbose);
  std::vector<const char*> argv{"focrt-test"};
  for (const auto& a : args) argv.push_back(a.c_str());
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  p.exit_status = cli.parse(static_cast<int>(argv.size()), argv.data());
  testing::internal::GetCapturedStdout();
  testing::internal::GetCapturedStderr();
  return p;
}

TEST(AppOptions, ValuesLandInTheirVariables) {
  const auto p = parse({"--deployment", "leg.yaml", "--duration", "2.5", "--fraction", "0.3", "--count", "12",
                        "--wire", "float", "--verbose"});
  EXPECT_FALSE(p.exit_status.has_value());
  EXPECT_EQ(p.path, "leg.yaml");
  EXPECT_DOUBLE_EQ(p.duration_s, 2.5);
  EXPECT_DOUBLE_EQ(p.fraction, 0.3);
  EXPECT_EQ(p.count, 12u);
  EXPECT_EQ(p.wire, "float");
  EXPECT_TRUE(p.verbose);
}

TEST(AppOptions, DefaultsStayWhenAnOptionIsNotGiven) {
  const auto p = parse({"--deployment", "leg.yaml"});
  EXPECT_FALSE(p.exit_status.has_value());
  EXPECT_DOUBLE_EQ(p.fraction, 0.6);
  EXPECT_EQ(p.count, 1u);
  EXPECT_FALSE(p.verbose);
}

TEST(AppOptions, HelpExitsZero) {
  EXPECT_EQ(parse({"--help"}).exit_status, 0);
}

TEST(AppOptions, EveryKindOfMistakeExitsTwo) {
  const std::vector<std::vector<std::string>> bad = {
      {},                                           // --deployment missing
      {"--deployment"},                             // value missing
      {"--deployment", "x", "--bogus"},             // unknown option
      {"--deployment", "x", "--duration", "1s"},    // trailing characters
      {"--deployment", "x", "--duration", "-1"},    // below the minimum
      {"--deployment", "x", "--duration", "nan"},   // not finite
      {"--deployment", "x", "--fraction", "0.95"},  // above the maximum
      {"--deployment", "x", "--count", "0"},        // below the minimum
      {"--deployment", "x", "--count", "-3"},       // negative whole number
      {"--deployment", "x", "--count", "2.5"},      // not whole
      {"--deployment", "x", "--wire", "double"},    // not a choice
  };
  for (const auto& args : bad) {
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_EQ(parse(args).exit_status, 2) << joined;
  }
}

TEST(AppOptions, UsageListsEveryOptionAndTheRequiredOne) {
  std::string path;
  unsigned n = 0;
  AppOptions cli("focrt-x", "");
  cli.add_deployment(&path).add_unsigned("--count", "N", &n, "how many");
  const std::string u = cli.usage();
  EXPECT_EQ(u.rfind("usage: focrt-x --deployment FILE [options]\n", 0), 0u) << u;
  EXPECT_NE(u.find("--count N"), std::string::npos) << u;
  EXPECT_NE(u.find("how many"), std::string::npos) << u;
}

TEST(AppOptions, OneBareArgumentIsThePositionalASecondIsAnError) {
  auto run = [](std::vector<const char*> argv, std::string* out) {
    AppOptions cli("focrt-x", "");
    cli.accept_positional(out, "DEPLOYMENT.yaml").add_deployment(out, false);
    testing::internal::CaptureStderr();
    const auto status = cli.parse(static_cast<int>(argv.size()), argv.data());
    testing::internal::GetCapturedStderr();
    return status;
  };
  std::string d;
  EXPECT_FALSE(run({"focrt-x", "leg.yaml"}, &d).has_value());
  EXPECT_EQ(d, "leg.yaml");
  EXPECT_EQ(run({"focrt-x", "a.yaml", "b.yaml"}, &d), 2);
  EXPECT_EQ(run({"focrt-x", "-x"}, &d), 2);
}

}  // namespace
}  // namespace focrt::robot
