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

// Parses the DDS/robot options shared by the tools: --deployment FILE (robot, domain and Cyclone file from
// the deployment), --robot NAME, --domain N, --interface IF (repeatable; replaces the loopback default),
// --peer ADDR (repeatable), --multicast, --cyclone-config XML_OR_URI. Later options override earlier ones.
// Removes what it consumed from args; returns false with `error` set on a malformed option.
bool parse_dds_args(std::vector<std::string>& args, DdsConfig& dds, std::string& robot, std::string* error);

}  // namespace focrt::telemetry
