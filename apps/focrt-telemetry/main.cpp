// focrt-telemetry DEPLOYMENT.yaml | --deployment DEPLOYMENT.yaml  [--duration S] [--verbose]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "telemetry_app.hpp"

int main(int argc, char** argv) {
  focrt::telemetry_app::Options opt;
  std::string deployment;
  focrt::cli::OptionParser cli(
      "focrt-telemetry",
      "  Bridges the robot's shared-memory topics to DDS (and, where the deployment enables it,\n"
      "  DDS setpoints back to focrt-supervisor). Below the RT processes' priorities.");
  cli.positional(&deployment, "DEPLOYMENT.yaml", false)
      .add_deployment(&deployment, false)
      .add_duration(&opt.duration_s)
      .add_verbose(&opt.verbose);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  if (deployment.empty()) {
    std::fprintf(stderr, "focrt-telemetry: a deployment is required\n%s", cli.usage().c_str());
    return 2;
  }
  auto d = focrt::config::load_deployment(deployment);
  if (!d) {
    std::fprintf(stderr, "%s\n", d.error().c_str());
    return 1;
  }
  if (!d->telemetry.enabled) {
    std::fprintf(stderr, "focrt-telemetry: telemetry is disabled in %s (telemetry.enabled: false)\n",
                 deployment.c_str());
    return 0;
  }
  return focrt::telemetry_app::run_telemetry(*d, opt);
}
