// Standalone mains of the telemetry tools (the focrt CLI wires the same functions):
//   focrt-echo TOPIC [--count N] [--duration S] [DDS options]
//   focrt-record FILE [--duration S] [DDS options]
//   focrt-plot FILE [--out PREFIX] [--format png|svg]
// DDS options: --deployment FILE | --robot NAME --domain N --interface IF --peer ADDR --multicast
//              --cyclone-config XML_OR_URI
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "focrt/rt/stop_signal.hpp"
#include "focrt/telemetry/tools.hpp"

namespace ft = focrt::telemetry;

namespace {

// Pulls "--name VALUE" out of args.
bool take_value(std::vector<std::string>& args, const char* name, std::string* out) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == name && i + 1 < args.size()) {
      *out = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      return true;
    }
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  (void)focrt::rt::install_stop_signal_handlers();
  std::string v;
#if defined(FOCRT_TOOL_PLOT)
  ft::PlotOptions o;
  if (take_value(args, "--out", &v)) o.output_prefix = v;
  if (take_value(args, "--format", &v)) o.format = v;
  if (args.size() != 1) {
    std::fprintf(stderr, "usage: focrt-plot FILE [--out PREFIX] [--format png|svg]\n");
    return 2;
  }
  o.path = args[0];
  return ft::run_plot(o);
#else
  ft::DdsConfig dds;
  std::string robot = "robot";
  double duration = 0.0;
  std::uint64_t count = 0;
  if (take_value(args, "--duration", &v)) duration = std::atof(v.c_str());
  if (take_value(args, "--count", &v)) count = std::strtoull(v.c_str(), nullptr, 10);
  std::string error;
  if (!ft::parse_dds_args(args, dds, robot, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  auto stop = [] { return focrt::rt::process_stop_flag().requested(); };
#if defined(FOCRT_TOOL_ECHO)
  if (args.size() != 1) {
    std::fprintf(stderr, "usage: focrt-echo TOPIC [--count N] [--duration S] [DDS options]\n");
    return 2;
  }
  ft::EchoOptions o;
  o.dds = dds;
  o.robot = robot;
  o.topic = args[0];
  o.max_samples = count;
  o.duration_s = duration;
  o.should_stop = stop;
  return ft::run_echo(o);
#else
  if (args.size() != 1 || count != 0) {
    std::fprintf(stderr, "usage: focrt-record FILE [--duration S] [DDS options]\n");
    return 2;
  }
  ft::RecordOptions o;
  o.dds = dds;
  o.robot = robot;
  o.path = args[0];
  o.duration_s = duration;
  o.should_stop = stop;
  return ft::run_record(o);
#endif
#endif
}
