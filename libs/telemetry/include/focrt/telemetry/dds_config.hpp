// The DDS (Cyclone) configuration of one focrt deployment: domain id, which network interfaces DDS may
// use, unicast peers and discovery limits. Cyclone takes its configuration as an XML string; this unit
// generates that string from the deployment's values so the deployment file stays the single source.
// The shipped default is loopback only: nothing leaves the machine unless the deployment names an
// interface. It must never read environment variables or files itself (the caller decides precedence).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace focrt::telemetry {

struct DdsConfig {
  std::uint32_t domain_id = 0;
  // Interface names (e.g. "lo", "eth0") or addresses. Loopback by default.
  std::vector<std::string> interfaces{"lo"};
  // Multicast discovery off by default: discovery goes to the unicast peers below instead.
  bool allow_multicast = false;
  std::vector<std::string> peers{"127.0.0.1"};
  // With unicast discovery each participant needs an index; Cyclone's default limit (9) is too low for a
  // robot (bridge + echo + record + ROS 2 nodes + tests).
  std::uint32_t max_auto_participant_index = 64;
  // When non-empty, used as the Cyclone configuration verbatim (an XML string or "file://..." URI),
  // instead of generating one from the fields above.
  std::string cyclone_config_override;
};

// The Cyclone XML configuration for `config` (the override if set).
[[nodiscard]] std::string cyclone_config_xml(const DdsConfig& config);

}  // namespace focrt::telemetry
