// The command line of a focrt process: one parser so that every binary takes --deployment FILE,
// --duration S, --verbose and --help alike, prints one usage text built from the same table, and rejects a
// mistyped number or an unknown option with a message naming it (a typo never silently becomes 0 or
// "forever"). Configure-time only (allocates, prints); never used after activation.
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace focrt::robot {

class AppOptions {
 public:
  // `process`: the binary's name (prefix of every message); `summary`: what it does, for --help.
  AppOptions(std::string process, std::string summary);

  // The options most processes share. deployment() is required unless the process says otherwise.
  AppOptions& add_deployment(std::string* path, bool required = true);
  AppOptions& add_duration(double* seconds);
  AppOptions& add_verbose(bool* verbose);

  AppOptions& add_flag(std::string name, bool* out, std::string help);
  AppOptions& add_string(std::string name, std::string value_name, std::string* out, std::string help);
  // A number in [min, max]; anything else (not a number, trailing characters, out of range) is an error.
  AppOptions& add_double(std::string name, std::string value_name, double* out, std::string help,
                         double min = -std::numeric_limits<double>::infinity(),
                         double max = std::numeric_limits<double>::infinity());
  AppOptions& add_unsigned(std::string name, std::string value_name, unsigned* out, std::string help,
                           unsigned min = 0, unsigned max = std::numeric_limits<unsigned>::max());
  // One of `choices`.
  AppOptions& add_choice(std::string name, std::vector<std::string> choices, std::string* out,
                         std::string help);

  // One bare (non-option) argument lands in `out` (focrt-telemetry DEPLOYMENT.yaml); a second is an error.
  AppOptions& accept_positional(std::string* out, std::string value_name);

  // Parses argv. Returns nothing when the process should go on; otherwise the exit status it should
  // return with: 0 after --help (usage on stdout), 2 after a usage error (message and usage on stderr).
  std::optional<int> parse(int argc, const char* const* argv);

  std::string usage() const;

 private:
  struct Option {
    std::string name;
    std::string value_name;  // empty: a flag
    std::string help;
    std::function<std::optional<std::string>(const std::string&)> apply;  // error message or nothing
    bool required = false;
    bool seen = false;
  };
  AppOptions& add(Option o);

  std::string process_;
  std::string summary_;
  std::vector<Option> options_;
  std::string* positional_ = nullptr;
  std::string positional_name_;
};

}  // namespace focrt::robot
