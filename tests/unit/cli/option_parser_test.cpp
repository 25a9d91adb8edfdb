// OptionParser, the command line of every focrt program: values land where they should, and every kind of
// mistake (unknown option, missing value, not a number, out of range, not a choice, missing --deployment,
// too many or too few positionals) stops the program with status 2 and a message that names the option
// and the value, instead of running with a silently wrong value. The usage text comes from the table.
#include "focrt/cli/option_parser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace focrt::cli {
namespace {

struct Parsed {
  std::string path;
  double duration_s = 0.0;
  double fraction = 0.6;
  double scale = 1.0;
  unsigned count = 1;
  std::string wire = "compact";
  std::vector<std::string> dirs;
  bool verbose = false;
  std::optional<int> exit_status;
  std::string out, err;
  OptionParser::Result result;
};

Parsed parse(std::vector<std::string> args) {
  Parsed p;
  OptionParser cli("focrt-test", "a test process");
  cli.add_deployment(&p.path)
      .add_duration(&p.duration_s)
      .add_double("--fraction", "F", &p.fraction, "a fraction", Range::between(0.05, 0.9))
      .add_double("--scale", "K", &p.scale, "a scale", Range::above_up_to(0.0, 1.0))
      .add_unsigned("--count", "N", &p.count, "a count", 1, 64)
      .add_choice("--wire", {"compact", "float"}, &p.wire, "a choice")
      .add_strings("--dir", "DIR", &p.dirs, "a repeatable one")
      .add_verbose(&p.verbose);
  p.result = cli.parse(args);  // without printing; then again as a main would, printing
  p.dirs.clear();
  std::vector<const char*> argv{"focrt-test"};
  for (const auto& a : args) argv.push_back(a.c_str());
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  p.exit_status = cli.parse(static_cast<int>(argv.size()), argv.data());
  p.out = testing::internal::GetCapturedStdout();
  p.err = testing::internal::GetCapturedStderr();
  return p;
}

TEST(OptionParser, ValuesLandInTheirVariables) {
  const auto p = parse({"--deployment", "leg.yaml", "--duration", "2.5", "--fraction", "0.3", "--count", "12",
                        "--wire", "float", "--scale", "1", "--dir", "a", "--dir", "b", "--verbose"});
  EXPECT_FALSE(p.exit_status.has_value()) << p.err;
  EXPECT_EQ(p.result.outcome, OptionParser::Outcome::kRun);
  EXPECT_EQ(p.path, "leg.yaml");
  EXPECT_DOUBLE_EQ(p.duration_s, 2.5);
  EXPECT_DOUBLE_EQ(p.fraction, 0.3);
  EXPECT_DOUBLE_EQ(p.scale, 1.0);
  EXPECT_EQ(p.count, 12u);
  EXPECT_EQ(p.wire, "float");
  EXPECT_EQ(p.dirs, (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(p.verbose);
  EXPECT_TRUE(p.out.empty());
  EXPECT_TRUE(p.err.empty());
}

TEST(OptionParser, DefaultsStayWhenAnOptionIsNotGiven) {
  const auto p = parse({"--deployment", "leg.yaml"});
  EXPECT_FALSE(p.exit_status.has_value());
  EXPECT_DOUBLE_EQ(p.fraction, 0.6);
  EXPECT_EQ(p.count, 1u);
  EXPECT_FALSE(p.verbose);
}

TEST(OptionParser, ALaterValueOverridesAnEarlierOne) {
  const auto p = parse({"--deployment", "a.yaml", "--count", "3", "--deployment", "b.yaml", "--count", "4"});
  EXPECT_FALSE(p.exit_status.has_value());
  EXPECT_EQ(p.path, "b.yaml");
  EXPECT_EQ(p.count, 4u);
}

TEST(OptionParser, AValueMayStartWithADash) {
  const auto p = parse({"--deployment", "x", "--dir", "--not-an-option"});
  EXPECT_FALSE(p.exit_status.has_value()) << p.err;
  EXPECT_EQ(p.dirs.back(), "--not-an-option");
}

TEST(OptionParser, HelpAnywhereExitsZeroWithTheUsageOnStdout) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"--help"}, {"--bogus", "-h"}}) {
    const auto p = parse(args);
    EXPECT_EQ(p.exit_status, 0);
    EXPECT_EQ(p.result.outcome, OptionParser::Outcome::kHelp);
    EXPECT_EQ(p.out.rfind("usage: focrt-test --deployment FILE [options]\n", 0), 0u) << p.out;
    EXPECT_TRUE(p.err.empty());
  }
}

struct Mistake {
  std::vector<std::string> args;
  const char* says;  // the message, which names the option and the value
};

class OptionParserMistake : public ::testing::TestWithParam<Mistake> {};

TEST_P(OptionParserMistake, ExitsTwoWithAMessageNamingOptionAndValue) {
  const auto p = parse(GetParam().args);
  EXPECT_EQ(p.exit_status, 2);
  EXPECT_EQ(p.result.outcome, OptionParser::Outcome::kError);
  EXPECT_EQ(p.result.error, GetParam().says);
  // On stderr: "<program>: <message>" then the usage; nothing on stdout.
  EXPECT_EQ(p.err.rfind(std::string("focrt-test: ") + GetParam().says + "\nusage: focrt-test", 0), 0u)
      << p.err;
  EXPECT_TRUE(p.out.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Cases, OptionParserMistake,
    ::testing::Values(
        Mistake{{}, "--deployment FILE is required"},
        Mistake{{"--deployment"}, "--deployment needs a value (FILE) (none given)"},
        Mistake{{"--deployment", ""}, "--deployment needs a value (FILE), got ''"},
        Mistake{{"--deployment", "x", "--bogus"}, "unknown option '--bogus'"},
        Mistake{{"--deployment", "x", "-x"}, "unknown option '-x'"},
        Mistake{{"--deployment", "x", "leg.yaml"}, "unexpected argument 'leg.yaml'"},
        Mistake{{"--deployment", "x", "--duration", "1s"}, "--duration needs a number >= 0, got '1s'"},
        Mistake{{"--deployment", "x", "--duration", "-1"}, "--duration needs a number >= 0, got '-1'"},
        Mistake{{"--deployment", "x", "--duration", "nan"}, "--duration needs a number >= 0, got 'nan'"},
        Mistake{{"--deployment", "x", "--duration", "inf"}, "--duration needs a number >= 0, got 'inf'"},
        Mistake{{"--deployment", "x", "--duration", " 2"}, "--duration needs a number >= 0, got ' 2'"},
        Mistake{{"--deployment", "x", "--duration"}, "--duration needs a number >= 0 (none given)"},
        Mistake{{"--deployment", "x", "--fraction", "0.95"},
                "--fraction needs a number 0.05 .. 0.9, got '0.95'"},
        Mistake{{"--deployment", "x", "--scale", "0"}, "--scale needs a number > 0 and <= 1, got '0'"},
        Mistake{{"--deployment", "x", "--count", "0"}, "--count needs a whole number 1 .. 64, got '0'"},
        Mistake{{"--deployment", "x", "--count", "-3"}, "--count needs a whole number 1 .. 64, got '-3'"},
        Mistake{{"--deployment", "x", "--count", "2.5"}, "--count needs a whole number 1 .. 64, got '2.5'"},
        Mistake{{"--deployment", "x", "--count", "99999999999999999999999"},
                "--count needs a whole number 1 .. 64, got '99999999999999999999999'"},
        Mistake{{"--deployment", "x", "--wire", "double"},
                "--wire needs one of compact|float, got 'double'"}));

TEST(OptionParser, UsageIsGeneratedFromTheTable) {
  std::string path;
  unsigned n = 0;
  double k = 0.0;
  OptionParser cli("focrt-x", "  what it does");
  cli.add_deployment(&path)
      .add_unsigned("--count", "N", &n, "how many")
      .add_double("--a-rather-long-option-name", "VALUE", &k, "first line\nsecond line");
  const std::string u = cli.usage();
  EXPECT_EQ(u,
            "usage: focrt-x --deployment FILE [options]\n"
            "  what it does\n"
            "  --deployment FILE       the robot's YAML deployment\n"
            "  --count N               how many\n"
            "  --a-rather-long-option-name VALUE\n"
            "                          first line\n"
            "                          second line\n"
            "  --help                  this text\n");
}

TEST(OptionParser, SynopsisAndEpilogReplaceAndExtendTheGeneratedText) {
  bool f = false;
  OptionParser cli("focrt-y");
  cli.add_flag("--pty", &f, "a flag").synopsis({"[options] [FILE|-]", "--pty [options]"}).epilog("  the end");
  EXPECT_EQ(cli.synopsis_text(), "usage: focrt-y [options] [FILE|-]\n       focrt-y --pty [options]\n");
  const std::string u = cli.usage();
  EXPECT_NE(u.find("  --pty                   a flag\n"), std::string::npos) << u;
  EXPECT_EQ(u.substr(u.size() - 10), "  the end\n");
}

TEST(OptionParser, OneBareArgumentIsThePositionalASecondIsAnError) {
  auto run = [](std::vector<std::string> args, std::string* out) {
    OptionParser cli("focrt-x", "");
    cli.positional(out, "DEPLOYMENT.yaml", false).add_deployment(out, false);
    return cli.parse(args);
  };
  std::string d;
  EXPECT_EQ(run({"leg.yaml"}, &d).outcome, OptionParser::Outcome::kRun);
  EXPECT_EQ(d, "leg.yaml");
  d.clear();
  EXPECT_EQ(run({}, &d).outcome, OptionParser::Outcome::kRun);
  EXPECT_TRUE(d.empty());
  EXPECT_EQ(run({"a.yaml", "b.yaml"}, &d).error,
            "expected at most one DEPLOYMENT.yaml, got 2 ('a.yaml', 'b.yaml')");
  EXPECT_EQ(run({"-x"}, &d).error, "unknown option '-x'");
}

TEST(OptionParser, ExactlyOnePositionalAndADashIsOne) {
  std::vector<std::string> files;
  OptionParser cli("focrt-record");
  cli.positionals(&files, "FILE", 1, 1);
  EXPECT_EQ(cli.parse({}).error, "expected one FILE, got 0");
  EXPECT_EQ(cli.parse({"a", "b"}).error, "expected one FILE, got 2 ('a', 'b')");
  EXPECT_EQ(cli.parse({"--hepl"}).error, "unknown option '--hepl'");
  ASSERT_EQ(cli.parse({"-"}).outcome, OptionParser::Outcome::kRun);
  EXPECT_EQ(files, std::vector<std::string>{"-"});
  EXPECT_EQ(cli.synopsis_text(), "usage: focrt-record FILE [options]\n");
}

TEST(OptionParser, CustomOptionsSeeEveryOccurrenceAndPhraseTheirRefusal) {
  std::vector<int> ids;
  OptionParser cli("focrt-fw-sim");
  cli.add_option("--id", "N", "an integer 1..126", "controller id",
                 [&](const std::string& v) -> std::optional<std::string> {
                   const auto n = to_unsigned(v);
                   if (!n || *n < 1 || *n > 126) return std::string();
                   for (int id : ids) {
                     if (id == static_cast<int>(*n)) return std::string("given twice");
                   }
                   ids.push_back(static_cast<int>(*n));
                   return std::nullopt;
                 });
  EXPECT_EQ(cli.parse({"--id", "1", "--id", "2"}).outcome, OptionParser::Outcome::kRun);
  EXPECT_EQ(ids, (std::vector<int>{1, 2}));
  EXPECT_EQ(cli.parse({"--id", "127"}).error, "--id needs an integer 1..126, got '127'");
  EXPECT_EQ(cli.parse({"--id", "2"}).error, "--id 2: given twice");
}

TEST(OptionParser, WholeStringConversions) {
  EXPECT_EQ(to_double("2.5"), 2.5);
  EXPECT_EQ(to_double("-1e3"), -1000.0);
  EXPECT_FALSE(to_double(""));
  EXPECT_FALSE(to_double("1.5x"));
  EXPECT_FALSE(to_double("nan"));
  EXPECT_FALSE(to_double("1e999"));  // overflows to inf
  EXPECT_EQ(to_unsigned("0"), 0u);
  EXPECT_EQ(to_unsigned("18446744073709551615"), 18446744073709551615ull);
  EXPECT_FALSE(to_unsigned("18446744073709551616"));
  EXPECT_FALSE(to_unsigned("+1"));
  EXPECT_FALSE(to_unsigned("-0"));
  EXPECT_FALSE(to_unsigned(""));
}

TEST(OptionParser, RangeSaysWhatItAccepts) {
  EXPECT_EQ(Range::any().describe(), "");
  EXPECT_EQ(Range::at_least(0).describe(), ">= 0");
  EXPECT_EQ(Range::above(0).describe(), "> 0");
  EXPECT_EQ(Range::between(15000, 60000).describe(), "15000 .. 60000");
  EXPECT_EQ(Range::above_up_to(0, 1).describe(), "> 0 and <= 1");
  EXPECT_TRUE(Range::above_up_to(0, 1).contains(1.0));
  EXPECT_FALSE(Range::above_up_to(0, 1).contains(0.0));
  EXPECT_TRUE(Range::at_least(0).contains(0.0));
  EXPECT_FALSE(Range::above(0).contains(0.0));
  EXPECT_TRUE(Range::any().contains(-1e300));
}

}  // namespace
}  // namespace focrt::cli
