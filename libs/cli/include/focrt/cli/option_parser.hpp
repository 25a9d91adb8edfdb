// The command line of every focrt program (the RT processes, focrt-telemetry, the focrt tool's
// subcommands, focrt-echo/-record/-plot, focrt-fw-sim): one parser, so that each binary takes its options
// alike, prints a usage text built from its own option table, and refuses an unknown option, a missing
// value or a bad number with a message naming the option and the value (a typo never silently becomes 0
// or "forever"). Options are matched exactly (`--name VALUE`, the value always the next argument, so it may
// itself start with '-'); "--help" and "-h" anywhere ask for the usage; an argument that does not start with
// '-', and "-" itself, is a positional. An option given twice takes its last value, except the repeatable
// ones (add_strings, add_option), which see every occurrence in order.
// Configure-time only (allocates, prints); never used after activation. Standard library only.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace focrt::cli {

// The numbers an option accepts: between min and max, either bound included or not.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_included = true;
  bool max_included = true;

  static Range any() { return {}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, true}; }
  static Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, true}; }
  static Range between(double lo, double hi) { return {lo, hi, true, true}; }
  static Range above_up_to(double lo, double hi) { return {lo, hi, false, true}; }

  bool contains(double x) const;
  // "", ">= 0", "> 0", "15000 .. 60000", "> 0 and <= 1"
  std::string describe() const;
};

// Whole-string conversions: "1.5x", "", " 2", "nan" and "inf" are not numbers; a whole number has digits
// only (no sign).
std::optional<double> to_double(std::string_view s);
std::optional<std::uint64_t> to_unsigned(std::string_view s);

class OptionParser {
 public:
  // What an add_option handler says about a value: nothing when it took it; otherwise why not. An empty
  // reason gives "<name> needs <accepts>, got '<value>'"; a non-empty one "<name> <value>: <reason>".
  using Apply = std::function<std::optional<std::string>(const std::string& value)>;

  enum class Outcome { kRun, kHelp, kError };
  struct Result {
    Outcome outcome = Outcome::kRun;
    std::string error;  // kError: the message, naming the option and the value
  };

  // `program`: the name in the usage line and the prefix of every message ("focrt launch");
  // `summary`: what it does, printed under the usage line(s).
  explicit OptionParser(std::string program, std::string summary = {});

  // The options focrt processes share: --deployment FILE (required unless said otherwise),
  // --duration S (a number >= 0; 0 = until stopped), --verbose.
  OptionParser& add_deployment(std::string* path, bool required = true);
  OptionParser& add_duration(double* seconds, std::string help = {});
  OptionParser& add_verbose(bool* verbose);

  OptionParser& add_flag(std::string name, bool* out, std::string help);
  // A non-empty string.
  OptionParser& add_string(std::string name, std::string value_name, std::string* out, std::string help);
  // Repeatable: every occurrence appends its value.
  OptionParser& add_strings(std::string name, std::string value_name, std::vector<std::string>* out,
                            std::string help);
  OptionParser& add_double(std::string name, std::string value_name, double* out, std::string help,
                           Range range = Range::any());
  OptionParser& add_unsigned(std::string name, std::string value_name, unsigned* out, std::string help,
                             unsigned min = 0, unsigned max = std::numeric_limits<unsigned>::max());
  OptionParser& add_unsigned(std::string name, std::string value_name, std::uint64_t* out, std::string help,
                             std::uint64_t min = 0,
                             std::uint64_t max = std::numeric_limits<std::uint64_t>::max());
  // One of `choices`.
  OptionParser& add_choice(std::string name, std::vector<std::string> choices, std::string* out,
                           std::string help);
  // Anything else, repeatable: `apply` sees each occurrence's value in order (an empty value_name makes it
  // a flag; `apply` then gets ""). `accepts` says what it takes, for the messages ("an id 1..126").
  OptionParser& add_option(std::string name, std::string value_name, std::string accepts, std::string help,
                           Apply apply);

  // The bare arguments: at least `min` and at most `max` of them (the message says "expected one FILE,
  // got 2"), collected in order.
  OptionParser& positionals(std::vector<std::string>* out, std::string value_name, std::size_t min,
                            std::size_t max);
  // One bare argument, required or optional.
  OptionParser& positional(std::string* out, std::string value_name, bool required);

  // The usage line(s) after "usage: <program> " (several lines: several forms); default: the positional,
  // the required options and "[options]".
  OptionParser& synopsis(std::vector<std::string> lines);
  // Text printed after the option table.
  OptionParser& epilog(std::string text);

  // Parses without printing. kHelp as soon as --help/-h is seen (nothing else is checked).
  Result parse(const std::vector<std::string>& args);
  // Parses argv[1..] and prints: nothing when the program should go on; otherwise the exit status to
  // return with: 0 after --help (usage on stdout), 2 after a mistake ("<program>: <message>" and the usage
  // on stderr).
  std::optional<int> parse(int argc, const char* const* argv);

  const std::string& program() const { return program_; }
  // "usage: ...", the summary, the option table (generated from the options added), the epilog.
  std::string usage() const;
  // Just the "usage:" line(s).
  std::string synopsis_text() const;

 private:
  struct Option {
    std::string name;
    std::string value_name;  // empty: a flag
    std::string accepts;     // "a number >= 0", ... (messages)
    std::string help;
    Apply apply;
    bool required = false;
    bool seen = false;
  };
  OptionParser& add(Option o);
  std::string refusal(const Option& o, const std::string& value, const std::string& reason) const;

  std::string program_;
  std::string summary_;
  std::vector<std::string> synopsis_;
  std::string epilog_;
  std::vector<Option> options_;
  std::vector<std::string>* positionals_ = nullptr;
  std::string positional_name_;
  std::size_t positional_min_ = 0;
  std::size_t positional_max_ = 0;
  std::string* single_positional_ = nullptr;
};

}  // namespace focrt::cli
