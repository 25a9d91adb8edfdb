// The telemetry command-line tools as library functions, so `focrt echo|record|plot` and the standalone
// focrt-echo / focrt-record / focrt-plot mains share one implementation:
//   run_echo    prints live samples of one topic readably (one block per sample)
//   run_record  writes every focrt topic into a record file (record_file.hpp) until stopped
//   run_plot    renders a record file to images with gnuplot (joint tracking, currents, latency histograms)
// Each returns a process exit status (0 = success) and prints errors to stderr. They never install signal
// handlers: the caller passes a should_stop predicate (e.g. reading its SIGINT flag) and optional limits.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "focrt/cli/option_parser.hpp"
#include "focrt/telemetry/dds_config.hpp"

namespace focrt::telemetry {

struct EchoOptions {
  DdsConfig dds;
  std::string robot = "robot";
  std::string topic;              // short name (motor_states, joint_states, ...) or a full DDS topic name
  std::uint64_t max_samples = 0;  // 0 = until stopped
  double duration_s = 0.0;        // 0 = until stopped
  std::FILE* out = stdout;
  std::function<bool()> should_stop;  // polled every 100 ms; e.g. the SIGINT flag
};
[[nodiscard]] int run_echo(const EchoOptions& options);

struct RecordOptions {
  DdsConfig dds;
  std::string robot = "robot";
  std::string path;
  double duration_s = 0.0;           // 0 = until stopped
  std::int32_t reader_depth = 2000;  // per-topic reader history: a slow disk may lag ~2 s at 1 kHz
  std::FILE* log = stderr;
  std::function<bool()> should_stop;  // polled every 100 ms; e.g. the SIGINT flag
};
[[nodiscard]] int run_record(const RecordOptions& options);

struct PlotOptions {
  std::string path;  // record file
  std::string
      output_prefix;  // images are <prefix>_joints.<fmt>, _currents, _latency; default: path minus ext
  std::string format = "png";  // png (pngcairo) or svg
  std::string gnuplot = "gnuplot";
  std::FILE* log = stderr;
};
// Writes the list of image files it produced into `written` if given.
[[nodiscard]] int run_plot(const PlotOptions& options, std::vector<std::string>* written = nullptr);

// The DDS/robot options shared by the tools, added to a parser (libs/cli): --deployment FILE (robot,
// domain and Cyclone settings from the deployment), --robot NAME, --domain N, --interface IF (repeatable;
// replaces the loopback default), --peer ADDR (repeatable), --multicast, --cyclone-config XML_OR_URI.
// Applied in order: a later option overrides what an earlier one set.
void add_dds_options(cli::OptionParser& parser, DdsConfig& dds, std::string& robot);

enum class Tool { kEcho, kRecord, kPlot };
const char* tool_name(Tool tool);  // "echo", "record", "plot"

// The command line of `focrt echo|record|plot` and of the standalone focrt-echo / -record / -plot.
struct ToolArgs {
  bool help = false;       // --help or -h: print tool_usage() and exit 0
  std::string positional;  // TOPIC (echo) or FILE (record, plot)
  DdsConfig dds;           // echo, record
  std::string robot = "robot";
  double duration_s = 0.0;  // echo, record: 0 = until stopped
  std::uint64_t count = 0;  // echo: 0 = no limit
  std::string output_prefix;
  std::string format = "png";  // plot
};

// Parses a tool's arguments with its option table (libs/cli). Every value is checked (`--duration 1s` is an
// error, not 0 = "forever"), an option the tool does not take is an error, and exactly one positional is
// required, which must not look like an option (a misspelt `--hepl` must not become the file a recording is
// written to). Returns false with `error` set (naming the option and the value).
bool parse_tool_args(Tool tool, std::vector<std::string> args, ToolArgs& out, std::string* error);
// "usage: <prefix> FILE [--duration S] [DDS options]\n" and the option table, generated from the same
// table that parses; prefix e.g. "focrt record".
std::string tool_usage(Tool tool, const std::string& prefix);
// Runs the tool with parsed arguments (run_echo / run_record / run_plot); returns its exit status.
[[nodiscard]] int run_tool(Tool tool, const ToolArgs& args, std::function<bool()> should_stop);

}  // namespace focrt::telemetry
