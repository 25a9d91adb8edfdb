#include "focrt/telemetry/deployment.hpp"

#include <filesystem>
#include <system_error>

namespace focrt::telemetry {

DdsConfig dds_config_from(const config::Deployment& d, std::string* warning) {
  DdsConfig c;
  c.domain_id = static_cast<std::uint32_t>(d.telemetry.domain_id);
  const std::string& file = d.telemetry.cyclonedds_config;
  if (!file.empty()) {
    std::error_code ec;
    const auto abs = std::filesystem::absolute(file, ec);
    if (!ec && std::filesystem::is_regular_file(abs, ec)) {
      c.cyclone_config_override = "file://" + abs.string();
    } else if (warning != nullptr) {
      *warning =
          "telemetry.cyclonedds_config '" + file +
          "' not found (relative to the working directory); using the built-in loopback-only configuration";
    }
  }
  return c;
}

std::vector<JointMapping> joints_from(const config::Deployment& d) {
  std::vector<JointMapping> joints;
  joints.reserve(d.motors.size());
  for (const auto& m : d.motors) {
    joints.push_back({m.joint, static_cast<std::uint8_t>(m.id)});
  }
  return joints;
}

BridgeConfig bridge_config_from(const config::Deployment& d, std::string* warning) {
  BridgeConfig c;
  c.robot = d.robot;
  c.dds = dds_config_from(d, warning);
  c.joints = joints_from(d);
  const auto& r = d.telemetry.rates;
  c.motor_states_hz = r.motor_states_hz;
  c.joint_states_hz = r.motor_states_hz;  // joint_states is the ROS 2 view of motor_states
  c.motor_commands_hz = r.motor_commands_hz;
  c.joint_commands_hz = r.joint_commands_hz;
  c.supervisor_status_hz = r.supervisor_status_hz;
  c.loop_stats_hz = r.loop_stats_hz;
  c.setpoints_enabled = d.telemetry.setpoints_enabled;
  return c;
}

}  // namespace focrt::telemetry

namespace focrt::telemetry {

std::optional<std::string> telemetry_priority_problem(const config::Deployment& d) {
  const auto self = config::effective_process_rt(d, "focrt-telemetry");
  if (!self) return std::string("focrt-telemetry is missing from the process table");
  if (self->policy != rt::SchedPolicy::kFifo) return std::nullopt;
  for (const char* rt_name : {"focrt-can-transport", "focrt-supervisor", "focrt-impedance"}) {
    const auto other = config::effective_process_rt(d, rt_name);
    if (other && other->policy == rt::SchedPolicy::kFifo && self->priority >= other->priority) {
      return "focrt-telemetry priority " + std::to_string(self->priority) + " is not below " + rt_name +
             "'s " + std::to_string(other->priority) + ": telemetry must never compete with the robot cycle";
    }
  }
  return std::nullopt;
}

}  // namespace focrt::telemetry
