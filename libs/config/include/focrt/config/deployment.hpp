// Deployment: everything one YAML file says about a robot — its name, CAN buses, motors (with limits and
// firmware settings), process scheduling overrides, controller, simulation, telemetry and supervisor. One
// serialize() visitor per struct is the schema (type, default, range, unit, description) that drives
// loading (load_deployment), validation and the reference documentation (deployment_schema_markdown).
// Loading reports every problem at once as `file:line:col: key.path: message` and returns no deployment
// when there is any; nothing may start from a deployment that did not load cleanly. Not RT: processes load
// it during configure and copy what their loop needs into fixed structures.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "focrt/config/firmware_schema.hpp"
#include "focrt/config/schema.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/rt/process_setup.hpp"
#include "focrt/rt/process_table.hpp"
#include "focrt/rt/status.hpp"

namespace focrt::config {

inline constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------------------
enum class BusType : std::uint8_t { kSim, kSocketcan };
template <>
struct EnumNames<BusType> {
  static constexpr std::array<std::pair<BusType, std::string_view>, 2> kNames{
      {{BusType::kSim, "sim"}, {BusType::kSocketcan, "socketcan"}}};
};

struct BusConfig {
  std::string name;
  BusType type = BusType::kSim;
  std::string interface;  // socketcan: kernel interface (can0); sim: shared-memory bus name
  std::int64_t arbitration_bitrate_bps = 1'000'000;
  std::int64_t data_bitrate_bps = 5'000'000;

  template <class A>
  void serialize(A* a) {
    a->visit("name", &name, Schema{.description = "bus name that motors[].bus refers to", .required = true});
    a->visit(
        "type", &type,
        Schema{.description = "sim: the simulated shared-memory bus; socketcan: a kernel CAN-FD interface"});
    a->visit(
        "interface", &interface,
        Schema{.description =
                   "socketcan interface (e.g. can0), or the simulated bus's name (default: robot-name)"});
    a->visit("arbitration_bitrate_bps", &arbitration_bitrate_bps,
             Schema{.description = "CAN-FD nominal (arbitration) bit rate",
                    .unit = "bit/s",
                    .min = 125'000,
                    .max = 1'000'000});
    a->visit("data_bitrate_bps", &data_bitrate_bps,
             Schema{.description = "CAN-FD data-phase bit rate",
                    .unit = "bit/s",
                    .min = 1'000'000,
                    .max = 8'000'000});
  }
};

// ---------------------------------------------------------------------------------------------------------
// sim_preset's choices: the names of libs/motor's preset table, the first being the default.
inline constexpr std::array<std::string_view, motor::kMotorPresetCount> kSimPresets = [] {
  std::array<std::string_view, motor::kMotorPresetCount> names{};
  for (std::size_t i = 0; i < names.size(); ++i) names[i] = motor::kMotorPresets<double>[i].name;
  return names;
}();

struct MotorConfig {
  int id = 0;
  std::string bus;
  std::string joint;
  int direction = 1;
  double gear_ratio = 1.0;
  double position_min_rad = -kPi;
  double position_max_rad = kPi;
  double velocity_limit_rad_s = 20.0;
  double torque_limit_Nm = 1.0;
  double current_limit_A = 10.0;
  std::string sim_preset = motor::kMotorPresets<double>[0].name;
  FirmwareConfig firmware;

  template <class A>
  void serialize(A* a) {
    a->visit("id", &id,
             Schema{.description = "CAN id of the controller", .min = 1, .max = 126, .required = true});
    a->visit("bus", &bus,
             Schema{.description = "name of the bus (buses[].name) the motor is on", .required = true});
    a->visit("joint", &joint,
             Schema{.description = "joint name (telemetry, joint_states)", .required = true});
    a->visit(
        "direction", &direction,
        Schema{
            .description = "+1 or -1: sign from the controller's output to the joint", .min = -1, .max = 1});
    a->visit(
        "gear_ratio", &gear_ratio,
        Schema{
            .description = "controller output revolutions per joint revolution", .min = 0.01, .max = 1000});
    a->visit("position_min_rad", &position_min_rad,
             Schema{.description = "lower joint position limit", .unit = "rad", .min = -1000, .max = 1000});
    a->visit("position_max_rad", &position_max_rad,
             Schema{.description = "upper joint position limit", .unit = "rad", .min = -1000, .max = 1000});
    a->visit("velocity_limit_rad_s", &velocity_limit_rad_s,
             Schema{.description = "joint speed above which the supervisor faults",
                    .unit = "rad/s",
                    .min = 0,
                    .max = 1000});
    a->visit("torque_limit_Nm", &torque_limit_Nm,
             Schema{.description = "largest joint torque the supervisor lets through",
                    .unit = "N m",
                    .min = 0,
                    .max = 500});
    a->visit("current_limit_A", &current_limit_A,
             Schema{.description = "largest q current the supervisor lets through",
                    .unit = "A",
                    .min = 0,
                    .max = 500});
    a->visit("sim_preset", &sim_preset,
             Schema{.description = "motor parameter set for focrt-motor-sim (libs/motor presets)",
                    .choices = kSimPresets});
    a->visit("firmware", &firmware,
             Schema{.description = "firmware config keys pushed to the controller at start-up (seed names)"});
  }
};

// ---------------------------------------------------------------------------------------------------------
struct ProcessOverride {
  std::optional<int> priority;
  std::optional<int> cpu;
  std::optional<double> rate_hz;

  template <class A>
  void serialize(A* a) {
    a->visit(
        "priority", &priority,
        Schema{
            .description = "SCHED_FIFO priority (0 = SCHED_OTHER)", .min = 0, .max = rt::kMaxFifoPriority});
    a->visit("cpu", &cpu, Schema{.description = "CPU to pin to (-1 = not pinned)", .min = -1, .max = 1023});
    a->visit("rate_hz", &rate_hz, Schema{.description = "cycle rate", .unit = "Hz", .min = 1, .max = 10000});
  }
};

inline constexpr std::array<std::string_view, 6> kProcessNames{
    rt::kProcessTable[0].name, rt::kProcessTable[1].name, rt::kProcessTable[2].name,
    rt::kProcessTable[3].name, rt::kProcessTable[4].name, rt::kProcessTable[5].name};

// ---------------------------------------------------------------------------------------------------------
enum class ControllerType : std::uint8_t { kJoint, kCartesian };
template <>
struct EnumNames<ControllerType> {
  static constexpr std::array<std::pair<ControllerType, std::string_view>, 2> kNames{
      {{ControllerType::kJoint, "joint"}, {ControllerType::kCartesian, "cartesian"}}};
};

enum class CommandOutput : std::uint8_t { kTorque, kPosition };
template <>
struct EnumNames<CommandOutput> {
  static constexpr std::array<std::pair<CommandOutput, std::string_view>, 2> kNames{
      {{CommandOutput::kTorque, "torque"}, {CommandOutput::kPosition, "position"}}};
};

// A joint set-point, optionally moving as position_rad + amplitude_rad·sin(2π t / period_s).
struct JointTarget {
  std::string joint;
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double feedforward_torque_Nm = 0.0;
  double amplitude_rad = 0.0;
  double period_s = 1.0;

  template <class A>
  void serialize(A* a) {
    a->visit("joint", &joint, Schema{.description = "joint name (motors[].joint)", .required = true});
    a->visit(
        "position_rad", &position_rad,
        Schema{.description = "set-point (centre of the sine)", .unit = "rad", .min = -1000, .max = 1000});
    a->visit("velocity_rad_s", &velocity_rad_s,
             Schema{.description = "velocity set-point", .unit = "rad/s", .min = -1000, .max = 1000});
    a->visit("feedforward_torque_Nm", &feedforward_torque_Nm,
             Schema{.description = "feed-forward torque", .unit = "N m", .min = -500, .max = 500});
    a->visit("amplitude_rad", &amplitude_rad,
             Schema{.description = "sine amplitude (0 = hold)", .unit = "rad", .min = 0, .max = 100});
    a->visit("period_s", &period_s,
             Schema{.description = "sine period", .unit = "s", .min = 0.01, .max = 1000});
  }
};

struct JointControllerConfig {
  double kp_Nm_rad = 2.0;
  double kd_Nms_rad = 0.05;
  std::vector<JointTarget> targets;

  template <class A>
  void serialize(A* a) {
    a->visit("kp_Nm_rad", &kp_Nm_rad,
             Schema{.description = "joint stiffness", .unit = "N m/rad", .min = 0, .max = 10000});
    a->visit("kd_Nms_rad", &kd_Nms_rad,
             Schema{.description = "joint damping", .unit = "N m s/rad", .min = 0, .max = 1000});
    a->visit("targets", &targets,
             Schema{.description = "set-point per joint (joints not listed hold 0 rad)"});
  }
};

enum class FootTrajectoryType : std::uint8_t { kHold, kCircle };
template <>
struct EnumNames<FootTrajectoryType> {
  static constexpr std::array<std::pair<FootTrajectoryType, std::string_view>, 2> kNames{
      {{FootTrajectoryType::kHold, "hold"}, {FootTrajectoryType::kCircle, "circle"}}};
};

// Foot trajectory in the hip frame (x forward, z up; the foot hangs at negative z).
struct FootTrajectory {
  FootTrajectoryType type = FootTrajectoryType::kCircle;
  std::array<double, 2> center_m{0.0, -0.2};
  double radius_m = 0.03;
  double period_s = 2.0;

  template <class A>
  void serialize(A* a) {
    a->visit("type", &type, Schema{.description = "hold: stay at center_m; circle: circle around center_m"});
    a->visit(
        "center_m", &center_m,
        Schema{.description = "foot position [x, z] in the hip frame", .unit = "m", .min = -5, .max = 5});
    a->visit("radius_m", &radius_m, Schema{.description = "circle radius", .unit = "m", .min = 0, .max = 1});
    a->visit("period_s", &period_s,
             Schema{.description = "one revolution", .unit = "s", .min = 0.05, .max = 1000});
  }
};

struct CartesianControllerConfig {
  std::array<double, 2> link_lengths_m{0.12, 0.12};
  std::array<double, 2> link_masses_kg{0.3, 0.2};
  std::array<double, 2> stiffness_N_m{300.0, 300.0};
  std::array<double, 2> damping_Ns_m{8.0, 8.0};
  bool gravity_compensation = true;
  FootTrajectory trajectory;

  template <class A>
  void serialize(A* a) {
    a->visit("link_lengths_m", &link_lengths_m,
             Schema{.description = "controller's model: thigh, shank", .unit = "m", .min = 0.01, .max = 2});
    a->visit(
        "link_masses_kg", &link_masses_kg,
        Schema{
            .description = "controller's model (gravity compensation)", .unit = "kg", .min = 0, .max = 50});
    a->visit("stiffness_N_m", &stiffness_N_m,
             Schema{.description = "Cartesian stiffness [x, z]", .unit = "N/m", .min = 0, .max = 100000});
    a->visit("damping_Ns_m", &damping_Ns_m,
             Schema{.description = "Cartesian damping [x, z]", .unit = "N s/m", .min = 0, .max = 10000});
    a->visit("gravity_compensation", &gravity_compensation,
             Schema{.description = "add the links' gravity torques"});
    a->visit("trajectory", &trajectory, Schema{.description = "foot trajectory"});
  }
};

struct ControllerConfig {
  ControllerType type = ControllerType::kJoint;
  CommandOutput output = CommandOutput::kTorque;
  JointControllerConfig joint;
  CartesianControllerConfig cartesian;

  template <class A>
  void serialize(A* a) {
    a->visit("type", &type,
             Schema{.description = "joint: per-joint spring-damper; cartesian: two-link leg impedance"});
    a->visit("output", &output,
             Schema{.description =
                        "torque: torque commands; position: moteus position mode with kp_scale/kd_scale"});
    a->visit("joint", &joint, Schema{.description = "joint-space controller"});
    a->visit("cartesian", &cartesian,
             Schema{.description = "Cartesian controller (exactly two motors: hip, knee)"});
  }
};

// ---------------------------------------------------------------------------------------------------------
enum class LoadType : std::uint8_t { kNone, kInertia, kLeg };
template <>
struct EnumNames<LoadType> {
  static constexpr std::array<std::pair<LoadType, std::string_view>, 3> kNames{
      {{LoadType::kNone, "none"}, {LoadType::kInertia, "inertia"}, {LoadType::kLeg, "leg"}}};
};

struct InertiaLoadConfig {
  double inertia_kgm2 = 1e-3;
  double damping_Nms_rad = 1e-3;

  template <class A>
  void serialize(A* a) {
    a->visit("inertia_kgm2", &inertia_kgm2,
             Schema{.description = "load inertia on each joint", .unit = "kg m^2", .min = 0, .max = 100});
    a->visit("damping_Nms_rad", &damping_Nms_rad,
             Schema{.description = "viscous friction", .unit = "N m s/rad", .min = 0, .max = 100});
  }
};

struct LegLoadConfig {
  std::array<double, 2> link_lengths_m{0.12, 0.12};
  std::array<double, 2> link_masses_kg{0.3, 0.2};
  double gravity_m_s2 = 9.81;
  double joint_damping_Nms_rad = 0.01;

  template <class A>
  void serialize(A* a) {
    a->visit("link_lengths_m", &link_lengths_m,
             Schema{.description = "thigh, shank (point masses at the link ends)",
                    .unit = "m",
                    .min = 0.01,
                    .max = 2});
    a->visit("link_masses_kg", &link_masses_kg,
             Schema{.description = "thigh, shank", .unit = "kg", .min = 0, .max = 50});
    a->visit("gravity_m_s2", &gravity_m_s2,
             Schema{.description = "gravity along -z", .unit = "m/s^2", .min = 0, .max = 20});
    a->visit("joint_damping_Nms_rad", &joint_damping_Nms_rad,
             Schema{.description = "viscous friction per joint", .unit = "N m s/rad", .min = 0, .max = 100});
  }
};

struct SimulationConfig {
  LoadType load = LoadType::kNone;
  InertiaLoadConfig inertia;
  LegLoadConfig leg;
  double bus_voltage_V = 24.0;
  double pwm_rate_hz = 40000.0;

  template <class A>
  void serialize(A* a) {
    a->visit("load", &load, Schema{.description = "mechanical load on the simulated motors"});
    a->visit("inertia", &inertia, Schema{.description = "load = inertia"});
    a->visit("leg", &leg,
             Schema{.description = "load = leg: two-link leg with gravity (two motors: hip, knee)"});
    a->visit("bus_voltage_V", &bus_voltage_V,
             Schema{.description = "simulated supply", .unit = "V", .min = 5, .max = 100});
    a->visit(
        "pwm_rate_hz", &pwm_rate_hz,
        Schema{.description = "simulated firmware PWM/ISR rate", .unit = "Hz", .min = 15000, .max = 60000});
  }
};

// ---------------------------------------------------------------------------------------------------------
struct TopicRates {
  double motor_states_hz = 100.0;
  double joint_commands_hz = 100.0;
  double motor_commands_hz = 100.0;
  double supervisor_status_hz = 10.0;
  double loop_stats_hz = 1.0;

  template <class A>
  void serialize(A* a) {
    const Schema r{.description = "DDS publish rate (0 = off; at most the cycle rate)",
                   .unit = "Hz",
                   .min = 0,
                   .max = 10000};
    a->visit("motor_states_hz", &motor_states_hz, r);
    a->visit("joint_commands_hz", &joint_commands_hz, r);
    a->visit("motor_commands_hz", &motor_commands_hz, r);
    a->visit("supervisor_status_hz", &supervisor_status_hz, r);
    a->visit("loop_stats_hz", &loop_stats_hz, r);
  }
};

struct TelemetryConfig {
  bool enabled = false;
  int domain_id = 0;
  std::string cyclonedds_config = "config/cyclonedds.xml";
  TopicRates rates;
  bool setpoints_enabled = false;
  double setpoint_timeout_s = 0.2;

  template <class A>
  void serialize(A* a) {
    a->visit("enabled", &enabled, Schema{.description = "start focrt-telemetry"});
    a->visit("domain_id", &domain_id, Schema{.description = "DDS domain", .min = 0, .max = 232});
    a->visit("cyclonedds_config", &cyclonedds_config,
             Schema{.description = "Cyclone DDS XML (CYCLONEDDS_URI); relative to the working directory"});
    a->visit("rates", &rates, Schema{.description = "per-topic DDS rates"});
    a->visit("setpoints_enabled", &setpoints_enabled,
             Schema{.description = "accept set-points from DDS rt/focrt/setpoints (off: ignored)"});
    a->visit("setpoint_timeout_s", &setpoint_timeout_s,
             Schema{.description = "older set-point: held (its position, zero velocity and feed-forward)",
                    .unit = "s",
                    .min = 0.001,
                    .max = 60});
  }
};

// ---------------------------------------------------------------------------------------------------------
template <>
struct EnumNames<interfaces::SafeAction> {
  static constexpr std::array<std::pair<interfaces::SafeAction, std::string_view>, 2> kNames{
      {{interfaces::SafeAction::kStop, "stop"}, {interfaces::SafeAction::kDamp, "damp"}}};
};

struct SupervisorConfig {
  interfaces::SafeAction safe_action = interfaces::SafeAction::kStop;
  double damping_kd_scale = 1.0;
  double heartbeat_timeout_s = 0.01;
  int stale_cycles_limit = 3;
  double command_timeout_s = 0.05;
  double max_winding_temp_C = 90.0;
  bool thermal_model = true;

  template <class A>
  void serialize(A* a) {
    a->visit("safe_action", &safe_action,
             Schema{.description = "stop: freewheel; damp: zero-velocity damping"});
    a->visit("damping_kd_scale", &damping_kd_scale,
             Schema{.description = "kd_scale used by damp", .min = 0, .max = 10});
    a->visit("heartbeat_timeout_s", &heartbeat_timeout_s,
             Schema{.description = "controller heartbeat older than this → safe action",
                    .unit = "s",
                    .min = 0.001,
                    .max = 10});
    a->visit("stale_cycles_limit", &stale_cycles_limit,
             Schema{.description = "consecutive missed replies before a motor counts as lost",
                    .min = 1,
                    .max = 1000});
    a->visit("command_timeout_s", &command_timeout_s,
             Schema{.description = "firmware watchdog timeout sent with every command",
                    .unit = "s",
                    .min = 0.001,
                    .max = 10});
    a->visit("max_winding_temp_C", &max_winding_temp_C,
             Schema{.description = "host thermal model limit", .unit = "C", .min = 0, .max = 250});
    a->visit("thermal_model", &thermal_model,
             Schema{.description = "run the host-side thermal model per motor"});
  }
};

// ---------------------------------------------------------------------------------------------------------
struct Deployment {
  std::string robot;
  bool allow_non_rt = false;
  std::vector<BusConfig> buses;
  std::vector<MotorConfig> motors;
  std::map<std::string, ProcessOverride> processes;
  ControllerConfig controller;
  SimulationConfig simulation;
  TelemetryConfig telemetry;
  SupervisorConfig supervisor;

  std::string source_file;  // set by the loader, not a YAML key

  template <class A>
  void serialize(A* a) {
    a->visit("robot", &robot,
             Schema{.description = "robot name: part of every shared-memory topic ([a-z0-9_-], 1-32 chars)",
                    .required = true});
    a->visit("allow_non_rt", &allow_non_rt,
             Schema{.description =
                        "development fallback: run SCHED_OTHER with a warning when RT is not permitted"});
    a->visit("buses", &buses, Schema{.description = "CAN buses", .min = 1, .max = 8, .required = true});
    a->visit("motors", &motors,
             Schema{.description = "motors",
                    .min = 1,
                    .max = static_cast<double>(interfaces::kMaxMotors),
                    .required = true});
    a->visit(
        "processes", &processes,
        Schema{.description = "per-process overrides of rt/process_table.hpp", .choices = kProcessNames});
    a->visit("controller", &controller, Schema{.description = "focrt-impedance"});
    a->visit("simulation", &simulation, Schema{.description = "focrt-motor-sim (sim buses)"});
    a->visit("telemetry", &telemetry, Schema{.description = "focrt-telemetry"});
    a->visit("supervisor", &supervisor, Schema{.description = "focrt-supervisor"});
  }

  const MotorConfig* find_motor(int id) const {
    for (const MotorConfig& m : motors) {
      if (m.id == id) return &m;
    }
    return nullptr;
  }
  bool uses_sim_bus() const {
    for (const BusConfig& b : buses) {
      if (b.type == BusType::kSim) return true;
    }
    return false;
  }
};

// Loads and validates a deployment file. On failure the error lists every problem, one per line, each as
// `file:line:col: key.path: message`.
rt::Result<Deployment> load_deployment(const std::string& path);
// The same from text; `file_label` is the name used in messages.
rt::Result<Deployment> load_deployment_from_string(const std::string& yaml_text,
                                                   const std::string& file_label);

// The process's scheduling: the table row with the deployment's overrides applied. nullopt for an unknown
// process name.
std::optional<rt::ProcessRtSpec> effective_process_rt(const Deployment& d, std::string_view process);
// Ready for rt::setup_realtime() (allow_non_rt from the deployment).
std::optional<rt::RtConfig> rt_config_for(const Deployment& d, std::string_view process);

// Markdown table of every deployment key (generated from the schema).
std::string deployment_schema_markdown();

}  // namespace focrt::config
