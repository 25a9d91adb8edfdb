#include "focrt/transport/setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>

#include "focrt/can/sim_bus.hpp"
#include "focrt/can/socket_can.hpp"
#include "focrt/protocol/registers.hpp"

namespace focrt::transport {

namespace {

// Largest magnitude an int16 register of scaling `s` carries (moteus' int16 resolution).
double int16_range(protocol::Scaling s) {
  const protocol::Lsb l = protocol::lsb_of(s, protocol::ValueType::kInt16);
  return 32767.0 * static_cast<double>(l.num) / static_cast<double>(l.den);
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

std::string compact_wire_range_problem(const config::MotorConfig& m) {
  const double gear = std::fabs(m.gear_ratio);
  const std::string motor = "motor " + std::to_string(m.id) + " (" + m.joint + "): ";
  const double position_rev =
      std::max(std::fabs(m.position_min_rad), std::fabs(m.position_max_rad)) * gear / kTwoPi;
  const double position_max = int16_range(protocol::Scaling::kPosition);
  if (position_rev > position_max) {
    return motor + "position limits reach " + fmt(position_rev) + " rev at the rotor (gear " + fmt(gear) +
           "), beyond the int16 position register's +-" + fmt(position_max) + " rev";
  }
  const double velocity_rev_s = m.velocity_limit_rad_s * gear / kTwoPi;
  const double velocity_max = int16_range(protocol::Scaling::kVelocity);
  if (velocity_rev_s > velocity_max) {
    return motor + "velocity_limit_rad_s " + fmt(m.velocity_limit_rad_s) + " is " + fmt(velocity_rev_s) +
           " rev/s at the rotor (gear " + fmt(gear) + "), beyond the int16 velocity register's +-" +
           fmt(velocity_max) + " rev/s";
  }
  const double torque_Nm = m.torque_limit_Nm / gear;
  const double torque_max = int16_range(protocol::Scaling::kTorque);
  if (torque_Nm > torque_max) {
    return motor + "torque_limit_Nm " + fmt(m.torque_limit_Nm) + " is " + fmt(torque_Nm) +
           " N.m at the rotor, beyond the int16 torque register's +-" + fmt(torque_max) + " N.m";
  }
  return {};
}

rt::Result<TransportSetup> transport_setup_from(const config::Deployment& d) {
  TransportSetup s;
  for (const config::MotorConfig& m : d.motors) {
    std::size_t bus = d.buses.size();
    for (std::size_t b = 0; b < d.buses.size(); ++b) {
      if (d.buses[b].name == m.bus) bus = b;
    }
    if (bus == d.buses.size()) {
      return rt::Result<TransportSetup>::failure("motor " + std::to_string(m.id) + ": unknown bus " + m.bus);
    }
    s.motors.push_back(
        TransportMotor{static_cast<std::uint8_t>(m.id), bus, JointMapping{m.direction, m.gear_ratio}});
  }
  const auto spec = config::effective_process_rt(d, "focrt-can-transport");
  const double rate = spec ? spec->rate_hz : 1000.0;
  s.options.period_ns = static_cast<std::int64_t>(1e9 / rate + 0.5);
  // A vetted command is at most two periods old when it is sent; older means the supervisor is late.
  s.options.command_max_age_ns = 2 * s.options.period_ns;
  for (const config::MotorConfig& m : d.motors) {
    if (std::string why = compact_wire_range_problem(m); !why.empty()) {
      s.compact_range_problem = std::move(why);
      break;
    }
  }
  return s;
}

std::vector<can::Bus*> OpenedBuses::pointers() const {
  std::vector<can::Bus*> p;
  for (const auto& b : buses) p.push_back(b.get());
  return p;
}

rt::Result<OpenedBuses> open_buses(const config::Deployment& d, std::chrono::milliseconds wait_for_sim) {
  OpenedBuses out;
  for (const config::BusConfig& b : d.buses) {
    if (b.type == config::BusType::kSim) {
      const auto end = std::chrono::steady_clock::now() + wait_for_sim;
      can::SimBusOpen o = can::SimBus::open(b.interface);
      while (!o.bus && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        o = can::SimBus::open(b.interface);
      }
      if (!o.bus) {
        return rt::Result<OpenedBuses>::failure("bus " + b.name + ": simulated bus '" + b.interface +
                                                "' not found (is focrt-motor-sim running?): " + o.error);
      }
      out.buses.push_back(std::move(o.bus));
    } else {
      can::SocketCanConfig c;
      c.interface = b.interface;
      can::SocketCanOpen o = can::SocketCan::open(c);
      if (!o.bus) return rt::Result<OpenedBuses>::failure("bus " + b.name + ": " + o.error);
      out.buses.push_back(std::move(o.bus));
    }
  }
  return out;
}

}  // namespace focrt::transport
