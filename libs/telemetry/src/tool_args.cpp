#include <cstdio>
#include <memory>
#include <optional>

#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/telemetry/deployment.hpp"
#include "focrt/telemetry/tools.hpp"

namespace focrt::telemetry {

namespace {

// The tool's option table (libs/cli): the same one parses its command line and prints its --help.
cli::OptionParser tool_parser(Tool tool, const std::string& prefix, ToolArgs& out,
                              std::vector<std::string>* positionals) {
  cli::OptionParser p(prefix);
  const char* what = tool == Tool::kEcho ? "TOPIC" : "FILE";
  p.positionals(positionals, what, 1, 1);
  switch (tool) {
    case Tool::kEcho:
      p.synopsis({"TOPIC [--count N] [--duration S] [DDS options]"})
          .add_unsigned("--count", "N", &out.count, "stop after N samples (default 0: no limit)")
          .add_duration(&out.duration_s, "stop after S seconds (default 0: until SIGINT)");
      break;
    case Tool::kRecord:
      p.synopsis({"FILE [--duration S] [DDS options]"})
          .add_duration(&out.duration_s, "stop after S seconds (default 0: until SIGINT)");
      break;
    case Tool::kPlot:
      p.synopsis({"FILE [--out PREFIX] [--format png|svg]"})
          .add_string(
              "--out", "PREFIX", &out.output_prefix,
              "images are PREFIX_joints.<fmt>, _currents, _latency (default: FILE minus its extension)")
          .add_choice("--format", {"png", "svg"}, &out.format, "image format (default png)");
      return p;
  }
  add_dds_options(p, out.dds, out.robot);
  return p;
}

}  // namespace

const char* tool_name(Tool tool) {
  switch (tool) {
    case Tool::kEcho:
      return "echo";
    case Tool::kRecord:
      return "record";
    case Tool::kPlot:
      return "plot";
  }
  return "?";
}

void add_dds_options(cli::OptionParser& p, DdsConfig& dds, std::string& robot) {
  // The first --interface / --peer replaces the default list; later ones add to it.
  auto interfaces_given = std::make_shared<bool>(false);
  auto peers_given = std::make_shared<bool>(false);
  p.add_option("--deployment", "FILE", "a deployment",
               "robot name, DDS domain and Cyclone settings from FILE",
               [&dds, &robot](const std::string& v) -> std::optional<std::string> {
                 auto d = config::load_deployment(v);
                 if (!d) return d.error();
                 std::string warning;
                 dds = dds_config_from(*d, &warning);
                 if (!warning.empty()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
                 robot = d->robot;
                 return std::nullopt;
               })
      .add_string("--robot", "NAME", &robot, "the robot's name in the topic names (default robot)")
      .add_option("--domain", "N", "a whole number 0 .. 232", "DDS domain id",
                  [&dds](const std::string& v) -> std::optional<std::string> {
                    const auto n = cli::to_unsigned(v);
                    if (!n || *n > 232) return std::string();  // domain ids 0..232 fit the RTPS port formula
                    dds.domain_id = static_cast<std::uint32_t>(*n);
                    return std::nullopt;
                  })
      .add_option("--interface", "IF", "a network interface",
                  "network interface (repeatable; default loopback)",
                  [&dds, interfaces_given](const std::string& v) -> std::optional<std::string> {
                    if (v.empty()) return std::string();
                    if (!*interfaces_given) dds.interfaces.clear();
                    *interfaces_given = true;
                    dds.interfaces.push_back(v);
                    return std::nullopt;
                  })
      .add_option("--peer", "ADDR", "a peer address", "unicast peer (repeatable)",
                  [&dds, peers_given](const std::string& v) -> std::optional<std::string> {
                    if (v.empty()) return std::string();
                    if (!*peers_given) dds.peers.clear();
                    *peers_given = true;
                    dds.peers.push_back(v);
                    return std::nullopt;
                  })
      .add_flag("--multicast", &dds.allow_multicast, "allow multicast discovery")
      .add_string("--cyclone-config", "XML_OR_URI", &dds.cyclone_config_override,
                  "Cyclone DDS configuration, replacing the generated one");
}

std::string tool_usage(Tool tool, const std::string& prefix) {
  ToolArgs scratch;
  std::vector<std::string> positionals;
  return tool_parser(tool, prefix, scratch, &positionals).usage();
}

bool parse_tool_args(Tool tool, std::vector<std::string> args, ToolArgs& out, std::string* error) {
  std::vector<std::string> positionals;
  cli::OptionParser p = tool_parser(tool, tool_name(tool), out, &positionals);
  const cli::OptionParser::Result r = p.parse(args);
  if (r.outcome == cli::OptionParser::Outcome::kHelp) {
    out.help = true;
    return true;
  }
  if (r.outcome == cli::OptionParser::Outcome::kError) {
    if (error) *error = r.error;
    return false;
  }
  out.positional = positionals.front();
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
