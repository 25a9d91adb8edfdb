#include "focrt/config/deployment.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "focrt/config/schema_doc.hpp"
#include "focrt/config/yaml_reader.hpp"

namespace focrt::config {

std::string Problem::to_string() const {
  std::string s = where.file;
  if (where.line > 0) s += ":" + std::to_string(where.line) + ":" + std::to_string(where.column);
  s += ": ";
  if (!path.empty()) s += path + ": ";
  s += message;
  return s;
}

std::string Diagnostics::report() const {
  std::vector<Problem> sorted = problems_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Problem& a, const Problem& b) {
    return std::tie(a.where.line, a.where.column) < std::tie(b.where.line, b.where.column);
  });
  std::string out;
  for (const Problem& p : sorted) {
    if (!out.empty()) out += '\n';
    out += p.to_string();
  }
  return out;
}

namespace {

std::string idx(const char* list, std::size_t i, const char* field) {
  return std::string(list) + "[" + std::to_string(i) + "]" + (field[0] ? "." : "") + field;
}

bool valid_robot_name(const std::string& s) {
  if (s.empty() || s.size() > 32) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// Checks that need more than one field. Every message points at the line of the offending key.
void cross_check(const Deployment& d, const YamlReader& r, Diagnostics& diag) {
  auto at = [&](const std::string& path) { return r.location_of(path); };

  if (!d.robot.empty() && !valid_robot_name(d.robot)) {
    diag.add(at("robot"), "robot", "\"" + d.robot + "\" must be 1-32 characters of a-z, 0-9, '_' or '-'");
  }

  std::map<std::string, std::size_t> bus_index;
  for (std::size_t i = 0; i < d.buses.size(); ++i) {
    const BusConfig& b = d.buses[i];
    if (b.name.empty()) continue;
    auto [it, fresh] = bus_index.emplace(b.name, i);
    if (!fresh) {
      diag.add(at(idx("buses", i, "name")), idx("buses", i, "name"),
               "duplicate bus name \"" + b.name + "\" (also buses[" + std::to_string(it->second) + "])");
    }
    if (b.type == BusType::kSocketcan && b.interface.empty()) {
      diag.add(at(idx("buses", i, "")), idx("buses", i, "interface"),
               "a socketcan bus needs `interface:` (e.g. can0)");
    }
    if (b.data_bitrate_bps < b.arbitration_bitrate_bps) {
      diag.add(at(idx("buses", i, "data_bitrate_bps")), idx("buses", i, "data_bitrate_bps"),
               "data bit rate must be >= the arbitration bit rate");
    }
  }

  std::map<int, std::size_t> ids;
  std::map<std::string, std::size_t> joints;
  for (std::size_t i = 0; i < d.motors.size(); ++i) {
    const MotorConfig& m = d.motors[i];
    if (m.id != 0) {
      auto [it, fresh] = ids.emplace(m.id, i);
      if (!fresh) {
        const Location first = at(idx("motors", it->second, "id"));
        diag.add(at(idx("motors", i, "id")), idx("motors", i, "id"),
                 "duplicate motor id " + std::to_string(m.id) + " (already used by motors[" +
                     std::to_string(it->second) + "] at line " + std::to_string(first.line) + ")");
      }
    }
    if (!m.joint.empty()) {
      auto [it, fresh] = joints.emplace(m.joint, i);
      if (!fresh) {
        diag.add(
            at(idx("motors", i, "joint")), idx("motors", i, "joint"),
            "duplicate joint name \"" + m.joint + "\" (also motors[" + std::to_string(it->second) + "])");
      }
    }
    if (!m.bus.empty() && !bus_index.count(m.bus)) {
      std::string names;
      for (const auto& [n, _] : bus_index) names += (names.empty() ? "" : ", ") + n;
      diag.add(at(idx("motors", i, "bus")), idx("motors", i, "bus"),
               "no bus named \"" + m.bus + "\" (buses: " + names + ")");
    }
    if (m.direction == 0) {
      diag.add(at(idx("motors", i, "direction")), idx("motors", i, "direction"),
               "direction must be +1 or -1");
    }
    if (m.position_min_rad >= m.position_max_rad) {
      diag.add(at(idx("motors", i, "position_max_rad")), idx("motors", i, "position_max_rad"),
               "position_max_rad must be greater than position_min_rad");
    }
  }

  for (std::size_t i = 0; i < d.controller.joint.targets.size(); ++i) {
    const std::string& j = d.controller.joint.targets[i].joint;
    if (!j.empty() && !joints.count(j)) {
      const std::string p = "controller.joint.targets[" + std::to_string(i) + "].joint";
      diag.add(at(p), p, "no motor drives a joint named \"" + j + "\"");
    }
  }
  if (d.controller.type == ControllerType::kCartesian && d.motors.size() != 2) {
    diag.add(at("controller.type"), "controller.type",
             "a cartesian controller drives a two-link leg: it needs exactly 2 motors, the deployment has " +
                 std::to_string(d.motors.size()));
  }
  if (d.simulation.load == LoadType::kLeg && d.motors.size() != 2) {
    diag.add(at("simulation.load"), "simulation.load",
             "the leg load is a two-link leg: it needs exactly 2 motors, the deployment has " +
                 std::to_string(d.motors.size()));
  }
}

rt::Result<Deployment> load_impl(const std::string& text, const std::string& label) {
  Diagnostics diag;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    diag.add(Location{label, e.mark.line + 1, e.mark.column + 1}, "", "YAML syntax error: " + e.msg);
    return rt::Result<Deployment>::failure(diag.report());
  }
  if (!root.IsMap()) {
    diag.add(Location{label, 1, 1}, "", "expected a mapping of deployment keys (robot, buses, motors, ...)");
    return rt::Result<Deployment>::failure(diag.report());
  }
  Deployment d;
  YamlReader reader(label, diag);
  reader.read_struct(root, "", d);
  cross_check(d, reader, diag);
  if (!diag.empty()) return rt::Result<Deployment>::failure(diag.report());
  d.source_file = label;
  for (BusConfig& b : d.buses) {
    if (b.type == BusType::kSim && b.interface.empty()) b.interface = d.robot + "-" + b.name;
  }
  return d;
}

}  // namespace

rt::Result<Deployment> load_deployment_from_string(const std::string& yaml_text,
                                                   const std::string& file_label) {
  return load_impl(yaml_text, file_label);
}

rt::Result<Deployment> load_deployment(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return rt::Result<Deployment>::failure(path + ": cannot open the deployment file (" +
                                           std::string(std::strerror(errno)) + ")");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return load_impl(ss.str(), path);
}

std::optional<rt::ProcessRtSpec> effective_process_rt(const Deployment& d, std::string_view process) {
  std::optional<rt::ProcessRtSpec> spec = rt::find_process_rt(process);
  if (!spec) return std::nullopt;
  auto it = d.processes.find(std::string(process));
  if (it == d.processes.end()) return spec;
  const ProcessOverride& o = it->second;
  if (o.priority) {
    spec->priority = *o.priority;
    spec->policy = *o.priority > 0 ? rt::SchedPolicy::kFifo : rt::SchedPolicy::kOther;
  }
  if (o.cpu) spec->cpu = *o.cpu;
  if (o.rate_hz) spec->rate_hz = *o.rate_hz;
  return spec;
}

std::optional<rt::RtConfig> rt_config_for(const Deployment& d, std::string_view process) {
  const auto spec = effective_process_rt(d, process);
  if (!spec) return std::nullopt;
  rt::RtConfig c;
  c.process_name = std::string(process);
  c.policy = spec->policy;
  c.priority = spec->priority;
  c.cpu = spec->cpu;
  c.allow_non_rt = d.allow_non_rt;
  return c;
}

std::string deployment_schema_markdown() {
  Deployment d;
  SchemaDoc doc;
  doc.document(d);
  return doc.markdown();
}

}  // namespace focrt::config
