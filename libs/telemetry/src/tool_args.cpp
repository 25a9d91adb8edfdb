#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "focrt/telemetry/tools.hpp"

namespace focrt::telemetry {

namespace {

bool parse_seconds(const std::string& v, double* out) {
  if (v.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(v.c_str(), &end);
  if (*end != '\0' || errno != 0 || !std::isfinite(d) || d < 0.0) return false;
  *out = d;
  return true;
}

bool parse_count(const std::string& v, std::uint64_t* out) {
  if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  const unsigned long long n = std::strtoull(v.c_str(), nullptr, 10);
  if (errno != 0) return false;
  *out = n;
  return true;
}

const char* positional_name(Tool tool) {
  return tool == Tool::kEcho ? "TOPIC" : "FILE";
}

}  // namespace

std::string tool_usage(Tool tool, const std::string& prefix) {
  switch (tool) {
    case Tool::kEcho:
      return "usage: " + prefix +
             " TOPIC [--count N] [--duration S] [DDS options]\n"
             "  DDS options: --deployment FILE | --robot NAME --domain N --interface IF --peer ADDR\n"
             "               --multicast --cyclone-config XML_OR_URI\n";
    case Tool::kRecord:
      return "usage: " + prefix +
             " FILE [--duration S] [DDS options]\n"
             "  DDS options: --deployment FILE | --robot NAME --domain N --interface IF --peer ADDR\n"
             "               --multicast --cyclone-config XML_OR_URI\n";
    case Tool::kPlot:
      return "usage: " + prefix + " FILE [--out PREFIX] [--format png|svg]\n";
  }
  return {};
}

bool parse_tool_args(Tool tool, std::vector<std::string> args, ToolArgs& out, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") {
      out.help = true;
      return true;
    }
  }
  if (tool != Tool::kPlot && !parse_dds_args(args, out.dds, out.robot, error)) return false;
  std::vector<std::string> positionals;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    if (tool != Tool::kPlot && a == "--duration") {
      if (!has_value || !parse_seconds(args[++i], &out.duration_s))
        return fail("--duration needs a number of seconds >= 0, e.g. --duration 10");
    } else if (tool == Tool::kEcho && a == "--count") {
      if (!has_value || !parse_count(args[++i], &out.count))
        return fail("--count needs a whole number of samples, e.g. --count 100");
    } else if (tool == Tool::kPlot && a == "--out") {
      if (!has_value) return fail("--out needs a file name prefix");
      out.output_prefix = args[++i];
    } else if (tool == Tool::kPlot && a == "--format") {
      if (!has_value || (args[i + 1] != "png" && args[i + 1] != "svg"))
        return fail("--format must be png or svg");
      out.format = args[++i];
    } else if (a.size() > 1 && a[0] == '-') {
      return fail("unknown option '" + a + "'");
    } else {
      positionals.push_back(a);
    }
  }
  if (positionals.size() != 1) {
    return fail(std::string("expected one ") + positional_name(tool) + ", got " +
                std::to_string(positionals.size()));
  }
  out.positional = positionals[0];
  return true;
}

int run_tool(Tool tool, const ToolArgs& a, std::function<bool()> should_stop) {
  switch (tool) {
    case Tool::kPlot: {
      PlotOptions o;
      o.path = a.positional;
      o.output_prefix = a.output_prefix;
      o.format = a.format;
      return run_plot(o);
    }
    case Tool::kEcho: {
      EchoOptions o;
      o.dds = a.dds;
      o.robot = a.robot;
      o.topic = a.positional;
      o.max_samples = a.count;
      o.duration_s = a.duration_s;
      o.should_stop = std::move(should_stop);
      return run_echo(o);
    }
    case Tool::kRecord: {
      RecordOptions o;
      o.dds = a.dds;
      o.robot = a.robot;
      o.path = a.positional;
      o.duration_s = a.duration_s;
      o.should_stop = std::move(should_stop);
      return run_record(o);
    }
  }
  return 2;
}

}  // namespace focrt::telemetry
