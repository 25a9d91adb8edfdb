#include "focrt/cli/option_parser.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <utility>

namespace focrt::cli {
namespace {

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

const char* count_word(std::size_t n) {
  static const char* const kWords[] = {"no", "one", "two", "three", "four"};
  return n < 5 ? kWords[n] : nullptr;
}

// "one FILE", "at most one DEPLOYMENT.yaml", "between one and three ARG"
std::string expected_count(std::size_t min, std::size_t max, const std::string& what) {
  auto word = [](std::size_t n) {
    const char* w = count_word(n);
    return w ? std::string(w) : std::to_string(n);
  };
  if (min == max) return word(min) + " " + what;
  if (min == 0) return "at most " + word(max) + " " + what;
  if (max == std::numeric_limits<std::size_t>::max()) return "at least " + word(min) + " " + what;
  return "between " + word(min) + " and " + word(max) + " " + what;
}

constexpr std::size_t kHelpColumn = 26;  // where the option table's help text starts

}  // namespace

bool Range::contains(double x) const {
  const bool lo = min_included ? x >= min : x > min;
  const bool hi = max_included ? x <= max : x < max;
  return lo && hi;
}

std::string Range::describe() const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  const std::string lo = std::string(min_included ? ">= " : "> ") + format_number(min);
  const std::string hi = std::string(max_included ? "<= " : "< ") + format_number(max);
  if (has_min && has_max) {
    if (min_included && max_included) return format_number(min) + " .. " + format_number(max);
    return lo + " and " + hi;
  }
  if (has_min) return lo;
  if (has_max) return hi;
  return {};
}

std::optional<double> to_double(std::string_view s) {
  if (s.empty() || s.front() == ' ' || s.front() == '\t') return std::nullopt;
  const std::string text(s);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::uint64_t> to_unsigned(std::string_view s) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string_view::npos) return std::nullopt;
  const std::string text(s);
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
  if (errno != 0) return std::nullopt;
  return static_cast<std::uint64_t>(v);
}

OptionParser::OptionParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

OptionParser& OptionParser::add(Option o) {
  options_.push_back(std::move(o));
  return *this;
}

OptionParser& OptionParser::add_deployment(std::string* path, bool required) {
  add_string("--deployment", "FILE", path, "the robot's YAML deployment");
  options_.back().required = required;
  return *this;
}

OptionParser& OptionParser::add_duration(double* seconds, std::string help) {
  return add_double("--duration", "S", seconds,
                    help.empty() ? "stop after S seconds (default: until SIGTERM/SIGINT)" : std::move(help),
                    Range::at_least(0.0));
}

OptionParser& OptionParser::add_verbose(bool* verbose) {
  return add_flag("--verbose", verbose,
                  "print a status line per second (for development: stdio inside the loop)");
}

OptionParser& OptionParser::add_flag(std::string name, bool* out, std::string help) {
  return add(
      {std::move(name), "", "", std::move(help), [out](const std::string&) -> std::optional<std::string> {
         *out = true;
         return std::nullopt;
       }});
}

OptionParser& OptionParser::add_string(std::string name, std::string value_name, std::string* out,
                                       std::string help) {
  std::string accepts = "a value (" + value_name + ")";
  return add({std::move(name), std::move(value_name), std::move(accepts), std::move(help),
              [out](const std::string& v) -> std::optional<std::string> {
                if (v.empty()) return std::string();
                *out = v;
                return std::nullopt;
              }});
}

OptionParser& OptionParser::add_strings(std::string name, std::string value_name,
                                        std::vector<std::string>* out, std::string help) {
  std::string accepts = "a value (" + value_name + ")";
  return add({std::move(name), std::move(value_name), std::move(accepts), std::move(help),
              [out](const std::string& v) -> std::optional<std::string> {
                if (v.empty()) return std::string();
                out->push_back(v);
                return std::nullopt;
              }});
}

OptionParser& OptionParser::add_double(std::string name, std::string value_name, double* out,
                                       std::string help, Range range) {
  const std::string bounds = range.describe();
  std::string accepts = "a number" + (bounds.empty() ? "" : " " + bounds);
  return add({std::move(name), std::move(value_name), std::move(accepts), std::move(help),
              [out, range](const std::string& v) -> std::optional<std::string> {
                const auto x = to_double(v);
                if (!x || !range.contains(*x)) return std::string();
                *out = *x;
                return std::nullopt;
              }});
}

OptionParser& OptionParser::add_unsigned(std::string name, std::string value_name, std::uint64_t* out,
                                         std::string help, std::uint64_t min, std::uint64_t max) {
  std::string accepts = "a whole number";
  if (min > 0 || max < std::numeric_limits<std::uint64_t>::max()) {
    // Appended piece by piece: GCC 12's -Wrestrict misfires on a chain of operator+ here.
    accepts.append(max == std::numeric_limits<std::uint64_t>::max() ? " >= " : " ");
    accepts.append(std::to_string(min));
    if (max < std::numeric_limits<std::uint64_t>::max()) accepts.append(" .. ").append(std::to_string(max));
  }
  return add({std::move(name), std::move(value_name), std::move(accepts), std::move(help),
              [out, min, max](const std::string& v) -> std::optional<std::string> {
                const auto x = to_unsigned(v);
                if (!x || *x < min || *x > max) return std::string();
                *out = *x;
                return std::nullopt;
              }});
}

OptionParser& OptionParser::add_unsigned(std::string name, std::string value_name, unsigned* out,
                                         std::string help, unsigned min, unsigned max) {
  // Through a 64-bit value, with the range capped at what `unsigned` holds.
  auto wide = std::make_shared<std::uint64_t>(0);
  add_unsigned(std::move(name), std::move(value_name), wide.get(), std::move(help), min, max);
  Option& o = options_.back();
  o.apply = [inner = std::move(o.apply), wide, out](const std::string& v) -> std::optional<std::string> {
    auto error = inner(v);
    if (!error) *out = static_cast<unsigned>(*wide);
    return error;
  };
  return *this;
}

OptionParser& OptionParser::add_choice(std::string name, std::vector<std::string> choices, std::string* out,
                                       std::string help) {
  std::string value_name;
  for (const auto& c : choices) value_name += (value_name.empty() ? "" : "|") + c;
  std::string accepts = "one of " + value_name;
  return add({std::move(name), value_name, std::move(accepts), std::move(help),
              [out, choices](const std::string& v) -> std::optional<std::string> {
                for (const auto& c : choices) {
                  if (c == v) {
                    *out = v;
                    return std::nullopt;
                  }
                }
                return std::string();
              }});
}

OptionParser& OptionParser::add_option(std::string name, std::string value_name, std::string accepts,
                                       std::string help, Apply apply) {
  return add({std::move(name), std::move(value_name), std::move(accepts), std::move(help), std::move(apply)});
}

OptionParser& OptionParser::positionals(std::vector<std::string>* out, std::string value_name,
                                        std::size_t min, std::size_t max) {
  positionals_ = out;
  single_positional_ = nullptr;
  positional_name_ = std::move(value_name);
  positional_min_ = min;
  positional_max_ = max;
  return *this;
}

OptionParser& OptionParser::positional(std::string* out, std::string value_name, bool required) {
  positionals_ = nullptr;
  single_positional_ = out;
  positional_name_ = std::move(value_name);
  positional_min_ = required ? 1 : 0;
  positional_max_ = 1;
  return *this;
}

OptionParser& OptionParser::synopsis(std::vector<std::string> lines) {
  synopsis_ = std::move(lines);
  return *this;
}

OptionParser& OptionParser::epilog(std::string text) {
  epilog_ = std::move(text);
  return *this;
}

std::string OptionParser::synopsis_text() const {
  std::vector<std::string> lines = synopsis_;
  if (lines.empty()) {
    std::string line;
    const bool takes_positional = positionals_ != nullptr || single_positional_ != nullptr;
    if (takes_positional) line += positional_min_ > 0 ? positional_name_ : "[" + positional_name_ + "]";
    for (const auto& o : options_) {
      if (o.required) line += (line.empty() ? "" : " ") + o.name + " " + o.value_name;
    }
    line += std::string(line.empty() ? "" : " ") + "[options]";
    lines.push_back(line);
  }
  std::string text;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    text += (i == 0 ? "usage: " : "       ") + program_ + " " + lines[i] + "\n";
  }
  return text;
}

std::string OptionParser::usage() const {
  std::string u = synopsis_text();
  if (!summary_.empty()) u += summary_ + (summary_.back() == '\n' ? "" : "\n");
  for (const auto& o : options_) {
    std::string left = "  " + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    if (left.size() + 2 <= kHelpColumn)
      left.resize(kHelpColumn, ' ');
    else
      left += "\n" + std::string(kHelpColumn, ' ');
    // Help text of several lines: each continuation indented to the help column.
    std::string help;
    for (char c : o.help) {
      help += c;
      if (c == '\n') help += std::string(kHelpColumn, ' ');
    }
    u += left + help + "\n";
  }
  u += std::string("  --help").append(kHelpColumn - 8, ' ') + "this text\n";
  if (!epilog_.empty()) u += epilog_ + (epilog_.back() == '\n' ? "" : "\n");
  return u;
}

std::string OptionParser::refusal(const Option& o, const std::string& value,
                                  const std::string& reason) const {
  if (reason.empty()) return o.name + " needs " + o.accepts + ", got '" + value + "'";
  return o.name + " " + value + ": " + reason;
}

OptionParser::Result OptionParser::parse(const std::vector<std::string>& args) {
  auto fail = [](std::string why) { return Result{Outcome::kError, std::move(why)}; };
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") return Result{Outcome::kHelp, {}};
  }
  for (auto& o : options_) o.seen = false;
  std::vector<std::string> bare;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    Option* match = nullptr;
    for (auto& o : options_) {
      if (o.name == a) match = &o;
    }
    if (match == nullptr) {
      if (a.size() > 1 && a[0] == '-') return fail("unknown option '" + a + "'");
      bare.push_back(a);
      continue;
    }
    std::string value;
    if (!match->value_name.empty()) {
      if (i + 1 >= args.size()) return fail(match->name + " needs " + match->accepts + " (none given)");
      value = args[++i];
    }
    if (const auto reason = match->apply(value)) return fail(refusal(*match, value, *reason));
    match->seen = true;
  }
  const bool takes_positional = positionals_ != nullptr || single_positional_ != nullptr;
  if (!takes_positional && !bare.empty()) return fail("unexpected argument '" + bare.front() + "'");
  if (takes_positional && (bare.size() < positional_min_ || bare.size() > positional_max_)) {
    std::string got = std::to_string(bare.size());
    for (std::size_t i = 0; i < bare.size(); ++i) got += (i == 0 ? " (" : ", ") + ("'" + bare[i] + "'");
    if (!bare.empty()) got += ")";
    return fail("expected " + expected_count(positional_min_, positional_max_, positional_name_) + ", got " +
                got);
  }
  for (const auto& o : options_) {
    if (o.required && !o.seen) return fail(o.name + " " + o.value_name + " is required");
  }
  if (positionals_ != nullptr) *positionals_ = bare;
  if (single_positional_ != nullptr && !bare.empty()) *single_positional_ = bare.front();
  return {};
}

std::optional<int> OptionParser::parse(int argc, const char* const* argv) {
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  const Result r = parse(args);
  switch (r.outcome) {
    case Outcome::kRun:
      return std::nullopt;
    case Outcome::kHelp:
      std::fputs(usage().c_str(), stdout);
      return 0;
    case Outcome::kError:
      std::fprintf(stderr, "%s: %s\n%s", program_.c_str(), r.error.c_str(), usage().c_str());
      return 2;
  }
  return 2;
}

}  // namespace focrt::cli
