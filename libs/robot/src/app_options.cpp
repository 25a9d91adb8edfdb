#include "focrt/robot/app_options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace focrt::robot {
namespace {

// Whole-string conversions: "1.5x", "" and "nan" are not numbers here.
std::optional<double> to_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<unsigned long> to_unsigned(const std::string& s) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const unsigned long v = std::strtoul(s.c_str(), &end, 10);
  if (errno != 0 || end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

AppOptions::AppOptions(std::string process, std::string summary)
    : process_(std::move(process)), summary_(std::move(summary)) {}

AppOptions& AppOptions::add(Option o) {
  options_.push_back(std::move(o));
  return *this;
}

AppOptions& AppOptions::add_deployment(std::string* path, bool required) {
  add_string("--deployment", "FILE", path, "the robot's YAML deployment");
  options_.back().required = required;
  return *this;
}

AppOptions& AppOptions::add_duration(double* seconds) {
  return add_double("--duration", "S", seconds, "stop after S seconds (default: until SIGTERM/SIGINT)", 0.0);
}

AppOptions& AppOptions::add_verbose(bool* verbose) {
  return add_flag("--verbose", verbose,
                  "print a status line per second (for development: stdio inside the loop)");
}

AppOptions& AppOptions::add_flag(std::string name, bool* out, std::string help) {
  return add({std::move(name), "", std::move(help), [out](const std::string&) -> std::optional<std::string> {
                *out = true;
                return std::nullopt;
              }});
}

AppOptions& AppOptions::add_string(std::string name, std::string value_name, std::string* out,
                                   std::string help) {
  return add({std::move(name), std::move(value_name), std::move(help),
              [out](const std::string& v) -> std::optional<std::string> {
                if (v.empty()) return "an empty value";
                *out = v;
                return std::nullopt;
              }});
}

AppOptions& AppOptions::add_double(std::string name, std::string value_name, double* out, std::string help,
                                   double min, double max) {
  return add({std::move(name), std::move(value_name), std::move(help),
              [out, min, max](const std::string& v) -> std::optional<std::string> {
                const auto x = to_double(v);
                if (!x) return "'" + v + "' is not a number";
                if (*x < min || *x > max) {
                  return "'" + v + "' is outside " + format_number(min) + " .. " + format_number(max);
                }
                *out = *x;
                return std::nullopt;
              }});
}

AppOptions& AppOptions::add_unsigned(std::string name, std::string value_name, unsigned* out,
                                     std::string help, unsigned min, unsigned max) {
  return add({std::move(name), std::move(value_name), std::move(help),
              [out, min, max](const std::string& v) -> std::optional<std::string> {
                const auto x = to_unsigned(v);
                if (!x) return "'" + v + "' is not a whole number";
                if (*x < min || *x > max) {
                  return "'" + v + "' is outside " + std::to_string(min) + " .. " + std::to_string(max);
                }
                *out = static_cast<unsigned>(*x);
                return std::nullopt;
              }});
}

AppOptions& AppOptions::add_choice(std::string name, std::vector<std::string> choices, std::string* out,
                                   std::string help) {
  std::string value_name;
  for (const auto& c : choices) value_name += (value_name.empty() ? "" : "|") + c;
  return add({std::move(name), value_name, std::move(help),
              [out, choices, value_name](const std::string& v) -> std::optional<std::string> {
                for (const auto& c : choices) {
                  if (c == v) {
                    *out = v;
                    return std::nullopt;
                  }
                }
                return "'" + v + "' is not one of " + value_name;
              }});
}

AppOptions& AppOptions::accept_positional(std::string* out, std::string value_name) {
  positional_ = out;
  positional_name_ = std::move(value_name);
  return *this;
}

std::string AppOptions::usage() const {
  std::string u = "usage: " + process_;
  if (positional_) u += " " + positional_name_;
  for (const auto& o : options_) {
    if (o.required) u += " " + o.name + " " + o.value_name;
  }
  u += " [options]\n";
  if (!summary_.empty()) u += summary_ + "\n";
  for (const auto& o : options_) {
    std::string left = "  " + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    if (left.size() < 26)
      left.resize(26, ' ');
    else
      left += "\n" + std::string(26, ' ');
    u += left + o.help + "\n";
  }
  u += "  --help                  this text\n";
  return u;
}

std::optional<int> AppOptions::parse(int argc, const char* const* argv) {
  auto fail = [this](const std::string& what) {
    std::fprintf(stderr, "%s: %s\n%s", process_.c_str(), what.c_str(), usage().c_str());
    return 2;
  };
  bool positional_seen = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(usage().c_str(), stdout);
      return 0;
    }
    Option* match = nullptr;
    for (auto& o : options_) {
      if (o.name == a) match = &o;
    }
    if (!match && positional_ && !a.empty() && a[0] != '-') {
      if (positional_seen) return fail("a second " + positional_name_ + " '" + a + "'");
      *positional_ = a;
      positional_seen = true;
      continue;
    }
    if (!match) return fail("unknown argument '" + a + "'");
    std::string value;
    if (!match->value_name.empty()) {
      if (i + 1 >= argc) return fail(a + " needs a value (" + match->value_name + ")");
      value = argv[++i];
    }
    if (const auto error = match->apply(value)) return fail(a + ": " + *error);
    match->seen = true;
  }
  for (const auto& o : options_) {
    if (o.required && !o.seen) return fail(o.name + " " + o.value_name + " is required");
  }
  return std::nullopt;
}

}  // namespace focrt::robot
