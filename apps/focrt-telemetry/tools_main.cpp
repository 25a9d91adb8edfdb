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

int main(int argc, char** argv) {
#if defined(FOCRT_TOOL_PLOT)
  const ft::Tool tool = ft::Tool::kPlot;
  const char* name = "focrt-plot";
#elif defined(FOCRT_TOOL_ECHO)
  const ft::Tool tool = ft::Tool::kEcho;
  const char* name = "focrt-echo";
#else
  const ft::Tool tool = ft::Tool::kRecord;
  const char* name = "focrt-record";
#endif
  ft::ToolArgs a;
  std::string error;
  if (!ft::parse_tool_args(tool, std::vector<std::string>(argv + 1, argv + argc), a, &error)) {
    std::fprintf(stderr, "%s: %s\n%s", name, error.c_str(), ft::tool_usage(tool, name).c_str());
    return 2;
  }
  if (a.help) {
    std::fputs(ft::tool_usage(tool, name).c_str(), stdout);
    return 0;
  }
  (void)focrt::rt::install_stop_signal_handlers();
  return ft::run_tool(tool, a, [] { return focrt::rt::process_stop_flag().requested(); });
}
