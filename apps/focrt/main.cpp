// focrt: the command-line tool. Each subcommand is a library object or function; this file parses the
// command line (libs/cli, one option table per subcommand, which is also its --help) and calls it:
//   launch  stack_tools::Launch (libs/stack_tools/launch.hpp): the stack of a deployment, started in order
//           with each process's readiness waited on, watched, stopped; its exit status
//   status  stack_tools::run_status: the live state of a running stack
//   echo, record, plot  telemetry::run_tool (libs/telemetry/tools.hpp)
#include <cstdio>
#include <string>
#include <vector>

#include "focrt/cli/option_parser.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/stack_tools/launch.hpp"
#include "focrt/stack_tools/status.hpp"
#include "focrt/telemetry/tools.hpp"

namespace {

using namespace focrt;
namespace ft = focrt::telemetry;

bool stop_requested() {
  return rt::process_stop_flag().requested();
}

cli::OptionParser launch_parser(stack_tools::LaunchOptions& o) {
  cli::OptionParser p(
      "focrt launch",
      "  Starts RouDi (unless one runs) and every process of the deployment, each after the\n"
      "  previous one reported ready; stops all on SIGTERM/SIGINT or after --duration.\n"
      "  Exit status: 0 clean, 1 a process failed to start, died or never became ready, 2 a bad\n"
      "  deployment, 3 (--demo) the leg did not track, 4 RouDi exited or wedged.");
  stack_tools::add_launch_options(p, o);
  return p;
}

cli::OptionParser status_parser(stack_tools::StatusOptions& o) {
  cli::OptionParser p("focrt status",
                      "  Supervisor state, per-motor mode/fault/position, cycle rate, end-to-end latency.");
  stack_tools::add_status_options(p, o);
  return p;
}

void usage(std::FILE* f) {
  stack_tools::LaunchOptions lo;
  stack_tools::StatusOptions so;
  std::fprintf(f, "%s%s", launch_parser(lo).synopsis_text().c_str(),
               status_parser(so).synopsis_text().c_str());
  for (ft::Tool t : {ft::Tool::kEcho, ft::Tool::kRecord, ft::Tool::kPlot}) {
    const std::string u = ft::tool_usage(t, std::string("focrt ") + ft::tool_name(t));
    std::fprintf(f, "%s", u.substr(0, u.find('\n') + 1).c_str());
  }
  std::fprintf(f, "'focrt COMMAND --help' describes each command's options.\n");
}

int cmd_launch(int argc, const char* const* argv) {
  stack_tools::LaunchOptions o;
  if (const auto exit_status = launch_parser(o).parse(argc, argv)) return *exit_status;
  stack_tools::Launch launch(o);
  return launch.run();
}

int cmd_status(int argc, const char* const* argv) {
  stack_tools::StatusOptions o;
  if (const auto exit_status = status_parser(o).parse(argc, argv)) return *exit_status;
  if (auto s = rt::install_stop_signal_handlers(); !s) {
    std::fprintf(stderr, "focrt status: %s\n", s.message().c_str());
    return 1;
  }
  return stack_tools::run_status(o, stop_requested);
}

int cmd_telemetry(ft::Tool tool, int argc, const char* const* argv) {
  const std::string name = std::string("focrt ") + ft::tool_name(tool);
  ft::ToolArgs a;
  std::string error;
  if (!ft::parse_tool_args(tool, std::vector<std::string>(argv + 1, argv + argc), a, &error)) {
    std::fprintf(stderr, "%s: %s\n%s", name.c_str(), error.c_str(), ft::tool_usage(tool, name).c_str());
    return 2;
  }
  if (a.help) {
    std::fputs(ft::tool_usage(tool, name).c_str(), stdout);
    return 0;
  }
  (void)rt::install_stop_signal_handlers();
  return ft::run_tool(tool, a, stop_requested);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  // Each subcommand parses argv[1..]: its own name stands where a program name would.
  const int sub_argc = argc - 1;
  const char* const* sub_argv = argv + 1;
  if (cmd == "launch") return cmd_launch(sub_argc, sub_argv);
  if (cmd == "status") return cmd_status(sub_argc, sub_argv);
  if (cmd == "echo") return cmd_telemetry(ft::Tool::kEcho, sub_argc, sub_argv);
  if (cmd == "record") return cmd_telemetry(ft::Tool::kRecord, sub_argc, sub_argv);
  if (cmd == "plot") return cmd_telemetry(ft::Tool::kPlot, sub_argc, sub_argv);
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  std::fprintf(stderr, "focrt: unknown command '%s'\n", cmd.c_str());
  usage(stderr);
  return 2;
}
