// focrt-telemetry DEPLOYMENT.yaml | --deployment DEPLOYMENT.yaml  [--duration S] [--queue N] [--verbose]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "focrt/config/deployment.hpp"
#include "telemetry_app.hpp"

int main(int argc, char** argv) {
  focrt::telemetry_app::Options opt;
  std::string deployment;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration" && i + 1 < argc) {
      opt.duration_s = std::atof(argv[++i]);
    } else if (a == "--queue" && i + 1 < argc) {
      opt.queue_capacity = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--deployment" && i + 1 < argc) {  // the RT processes' spelling, accepted too
      deployment = argv[++i];
    } else if (a == "--verbose") {
      opt.verbose = true;
    } else if (deployment.empty() && !a.empty() && a[0] != '-') {
      deployment = a;
    } else {
      deployment.clear();
      break;
    }
  }
  if (deployment.empty()) {
    std::fprintf(
        stderr,
        "usage: focrt-telemetry DEPLOYMENT.yaml | --deployment DEPLOYMENT.yaml  [--duration S] [--queue N] "
        "[--verbose]\n");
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
