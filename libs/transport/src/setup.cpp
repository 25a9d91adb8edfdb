#include "focrt/transport/setup.hpp"

#include <thread>

#include "focrt/can/sim_bus.hpp"
#include "focrt/can/socket_can.hpp"

namespace focrt::transport {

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
