// From a loaded deployment (libs/config) to the telemetry layer's configuration: the DDS domain and
// Cyclone configuration file, the joint mapping of every motor, and the per-topic rates. The deployment's
// `telemetry.cyclonedds_config` names a Cyclone XML file (relative to the working directory); when that file
// does not exist the generated loopback-only default is used and `warning` says so — the fallback can only
// narrow what DDS reaches, never widen it. Never reads the environment (CYCLONEDDS_URI is not consulted:
// the deployment is the single source).
#pragma once

#include <optional>
#include <string>

#include "focrt/config/deployment.hpp"
#include "focrt/telemetry/bridge.hpp"
#include "focrt/telemetry/dds_config.hpp"

namespace focrt::telemetry {

[[nodiscard]] DdsConfig dds_config_from(const config::Deployment& d, std::string* warning = nullptr);
[[nodiscard]] std::vector<JointMapping> joints_from(const config::Deployment& d);
[[nodiscard]] BridgeConfig bridge_config_from(const config::Deployment& d, std::string* warning = nullptr);

}  // namespace focrt::telemetry

namespace focrt::telemetry {

// The telemetry process must run below every RT process of the robot cycle (transport, supervisor,
// controller): SCHED_OTHER, or a SCHED_FIFO priority lower than theirs. Returns the reason when the
// deployment's process overrides break that rule, nullopt when they keep it.
[[nodiscard]] std::optional<std::string> telemetry_priority_problem(const config::Deployment& d);

}  // namespace focrt::telemetry
