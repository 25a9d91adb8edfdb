// The positional arguments of the test programs (DDS readers and publishers, probes, peers): parsed by
// cli::OptionParser (usage, --help, the count), converted here one by one with cli's whole-string
// conversions, so a bad number is refused naming the argument and the value instead of becoming 0.
// Header-only; its users link focrt::cli.
#pragma once

#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "focrt/cli/option_parser.hpp"

namespace focrt::test {

// `value` as a number; nullopt after "<program>: <name> needs a number, got '<value>'" on stderr.
inline std::optional<double> number_arg(const cli::OptionParser& cli, const char* name,
                                        const std::string& value) {
  const auto v = cli::to_double(value);
  if (!v)
    std::fprintf(stderr, "%s: %s needs a number, got '%s'\n", cli.program().c_str(), name, value.c_str());
  return v;
}

// `value` as a whole number up to `max`; nullopt after the message on stderr.
inline std::optional<std::uint64_t> whole_arg(const cli::OptionParser& cli, const char* name,
                                              const std::string& value,
                                              std::uint64_t max = std::numeric_limits<std::uint64_t>::max()) {
  const auto v = cli::to_unsigned(value);
  if (v && *v <= max) return v;
  std::fprintf(stderr, "%s: %s needs a whole number 0..%llu, got '%s'\n", cli.program().c_str(), name,
               static_cast<unsigned long long>(max), value.c_str());
  return std::nullopt;
}

}  // namespace focrt::test
