#include "focrt/sim/sim_rig.hpp"

#include <cmath>
#include <numbers>

#include "focrt/motor/presets.hpp"

namespace focrt::sim {

namespace {
// Coulomb friction of a rotor inside the leg integrator, regularised as τc·tanh(ω/ω0): below ~ω0 it acts as
// a stiff viscous term (τc/ω0 = 0.3 N·m·s/rad for the X4114 class), which the 25 µs RK4 step integrates
// stably, instead of a sign() discontinuity that would chatter around zero speed.
constexpr double kCoulombRegularisation_rad_s = 0.01;
}  // namespace

std::optional<motor::MotorParams<float>> preset_params(const std::string& name) {
  const motor::MotorPreset<float>* p = motor::find_motor_preset<float>(name.c_str());
  if (p == nullptr) return std::nullopt;
  return p->make();
}

rt::Result<SimRigConfig> rig_config_from(const config::Deployment& d, int plant_substeps) {
  using R = rt::Result<SimRigConfig>;
  SimRigConfig c;
  c.bus_count = d.buses.size();
  for (const config::MotorConfig& m : d.motors) {
    SimMotor s;
    s.id = static_cast<std::uint8_t>(m.id);
    s.bus = d.buses.size();
    for (std::size_t b = 0; b < d.buses.size(); ++b) {
      if (d.buses[b].name == m.bus) s.bus = b;
    }
    if (s.bus == d.buses.size())
      return R::failure("motor " + std::to_string(m.id) + ": unknown bus " + m.bus);
    s.direction = m.direction;
    s.gear_ratio = m.gear_ratio;
    const auto p = preset_params(m.sim_preset);
    if (!p) return R::failure("motor " + std::to_string(m.id) + ": unknown sim_preset " + m.sim_preset);
    s.params = *p;
    c.motors.push_back(s);
  }
  switch (d.simulation.load) {
    case config::LoadType::kNone:
      c.load = SimLoad::kNone;
      break;
    case config::LoadType::kInertia:
      c.load = SimLoad::kInertia;
      c.load_inertia_kgm2 = d.simulation.inertia.inertia_kgm2;
      c.load_damping_Nms_rad = d.simulation.inertia.damping_Nms_rad;
      break;
    case config::LoadType::kLeg: {
      c.load = SimLoad::kLeg;
      if (d.motors.size() < 2) return R::failure("simulation.load leg needs two motors (hip, knee)");
      std::optional<std::size_t> hip, knee;
      for (std::size_t i = 0; i < d.motors.size(); ++i) {
        if (d.motors[i].joint == "hip") hip = i;
        if (d.motors[i].joint == "knee") knee = i;
      }
      c.leg_motors = {hip.value_or(0), knee.value_or(1)};
      if (c.leg_motors[0] == c.leg_motors[1])
        return R::failure("simulation.load leg: hip and knee are one motor");
      c.leg.link_lengths_m = d.simulation.leg.link_lengths_m;
      c.leg.link_masses_kg = d.simulation.leg.link_masses_kg;
      c.leg.gravity_m_s2 = d.simulation.leg.gravity_m_s2;
      c.leg.joint_damping_Nms_rad = {d.simulation.leg.joint_damping_Nms_rad,
                                     d.simulation.leg.joint_damping_Nms_rad};
      break;
    }
  }
  c.pwm_rate_Hz = d.simulation.pwm_rate_hz;
  c.bus_voltage_V = d.simulation.bus_voltage_V;
  c.plant_substeps = plant_substeps;
  return c;
}

rt::Result<std::unique_ptr<SimRig>> SimRig::create(const SimRigConfig& config) {
  using R = rt::Result<std::unique_ptr<SimRig>>;
  if (config.motors.empty()) return R::failure("sim: no motors");
  if (!(config.pwm_rate_Hz >= 15000.0 && config.pwm_rate_Hz <= 60000.0)) {
    return R::failure("sim: PWM rate must be 15-60 kHz");
  }
  const double per_ms = config.pwm_rate_Hz / 1000.0;
  if (std::fabs(per_ms - std::round(per_ms)) > 1e-9) {
    return R::failure(
        "sim: the PWM rate must be a whole number of periods per millisecond (lock-step chunks)");
  }
  if (config.plant_substeps < 1 || config.plant_substeps > 64) return R::failure("sim: plant substeps 1..64");
  std::unique_ptr<SimRig> rig(new SimRig(config));
  rig->periods_per_ms_ = static_cast<std::uint32_t>(std::lround(per_ms));
  rig->by_bus_.resize(config.bus_count);
  for (std::size_t i = 0; i < config.motors.size(); ++i) {
    const SimMotor& m = config.motors[i];
    if (m.bus >= config.bus_count) return R::failure("sim: motor " + std::to_string(m.id) + " on no bus");
    if (!(m.gear_ratio > 0.0))
      return R::failure("sim: motor " + std::to_string(m.id) + ": gear ratio must be > 0");
    motor::MotorParams<float> p = m.params;
    if (config.load == SimLoad::kInertia) {
      // A rigid load seen through the gear: J/N² and b/N² at the rotor.
      const double n2 = m.gear_ratio * m.gear_ratio;
      p.inertia_kgm2 += static_cast<float>(config.load_inertia_kgm2 / n2);
      p.viscous_Nms_rad += static_cast<float>(config.load_damping_Nms_rad / n2);
    }
    auto cc = fw::can::host::controller_config_for<float>(m.id, p, static_cast<float>(config.pwm_rate_Hz));
    cc.sil.vbus_V = static_cast<float>(config.bus_voltage_V);
    cc.sil.substeps = config.plant_substeps;
    rig->controllers_.push_back(std::make_unique<Controller>(cc));
    rig->by_bus_[m.bus].push_back(i);
  }
  if (config.load == SimLoad::kLeg) {
    for (const std::size_t j : config.leg_motors) {
      if (j >= config.motors.size()) return R::failure("sim: leg motor index out of range");
    }
    TwoLinkLegParams lp = config.leg;
    for (int j = 0; j < 2; ++j) {
      const SimMotor& m = config.motors[config.leg_motors[static_cast<std::size_t>(j)]];
      lp.extra_inertia_kgm2[static_cast<std::size_t>(j)] =
          static_cast<double>(m.params.inertia_kgm2) * m.gear_ratio * m.gear_ratio;
    }
    rig->leg_.emplace(lp);
    rig->place_leg_rotors();
  }
  return R(std::move(rig));
}

void SimRig::prescribe_leg_rotors(const LegState& next) {
  const double dt = period_s();
  for (std::size_t j = 0; j < 2; ++j) {
    const std::size_t i = config_.leg_motors[j];
    const double n = static_cast<double>(config_.motors[i].direction) * config_.motors[i].gear_ratio;
    const double mean_rad_s = n * (next.q_rad[j] - leg_state_.q_rad[j]) / dt;
    controllers_[i]->sil().plant().motor().lock_speed(static_cast<float>(mean_rad_s));
  }
}

void SimRig::place_leg_rotors() {
  for (std::size_t j = 0; j < 2; ++j) {
    const std::size_t i = config_.leg_motors[j];
    const double n = static_cast<double>(config_.motors[i].direction) * config_.motors[i].gear_ratio;
    auto& pm = controllers_[i]->sil().plant().motor();
    motor::PmsmState<float> s = pm.state();
    // Whole turns as an integer and the rest in [0, 2π): float keeps its resolution at any angle.
    const double theta = n * leg_state_.q_rad[j];
    const double turns = std::floor(theta / (2.0 * std::numbers::pi));
    s.mech_turns = static_cast<std::int64_t>(turns);
    s.theta_mech_rad = static_cast<float>(theta - turns * 2.0 * std::numbers::pi);
    s.omega_mech_rad_s = static_cast<float>(n * leg_state_.qd_rad_s[j]);
    pm.set_state(s);
    pm.lock_speed(s.omega_mech_rad_s);
  }
}

void SimRig::set_leg_state(const LegState& s) {
  if (!leg_) return;
  leg_state_ = s;
  place_leg_rotors();
}

void SimRig::step_period() {
  LegState next{};
  if (leg_) {
    std::array<double, 2> tau_e{};
    std::array<double, 2> n{};
    std::array<double, 2> b{};
    std::array<double, 2> tc{};
    for (std::size_t j = 0; j < 2; ++j) {
      const std::size_t i = config_.leg_motors[j];
      const auto& pm = controllers_[i]->sil().plant().motor();
      tau_e[j] = static_cast<double>(pm.torque_Nm());
      n[j] = static_cast<double>(config_.motors[i].direction) * config_.motors[i].gear_ratio;
      b[j] = static_cast<double>(pm.params().viscous_Nms_rad);
      tc[j] = static_cast<double>(pm.params().coulomb_Nm);
    }
    // Joint torque of each motor through its gear (power conserved: τ_joint = n·τ_rotor), the rotor's own
    // friction taken at the rotor speed n·q̇.
    auto tau = [&](const LegState& x) {
      std::array<double, 2> t{};
      for (std::size_t j = 0; j < 2; ++j) {
        const double w = n[j] * x.qd_rad_s[j];
        t[j] = n[j] * (tau_e[j] - b[j] * w - tc[j] * std::tanh(w / kCoulombRegularisation_rad_s));
      }
      return t;
    };
    next = leg_state_;
    leg_->rk4_step(next, period_s(), tau);
    prescribe_leg_rotors(next);
  }
  for (auto& c : controllers_) c->sil().step();
  if (leg_) {
    leg_state_ = next;
    place_leg_rotors();
  }
  ++periods_;
}

double SimRig::joint_position_rad(std::size_t i) const {
  if (leg_) {
    for (std::size_t j = 0; j < 2; ++j) {
      if (config_.leg_motors[j] == i) return leg_state_.q_rad[j];
    }
  }
  const auto& s = controllers_[i]->sil().plant().motor().state();
  const double theta =
      static_cast<double>(s.mech_turns) * 2.0 * std::numbers::pi + static_cast<double>(s.theta_mech_rad);
  return static_cast<double>(config_.motors[i].direction) * theta / config_.motors[i].gear_ratio;
}

double SimRig::joint_velocity_rad_s(std::size_t i) const {
  if (leg_) {
    for (std::size_t j = 0; j < 2; ++j) {
      if (config_.leg_motors[j] == i) return leg_state_.qd_rad_s[j];
    }
  }
  const auto& s = controllers_[i]->sil().plant().motor().state();
  return static_cast<double>(config_.motors[i].direction) * static_cast<double>(s.omega_mech_rad_s) /
         config_.motors[i].gear_ratio;
}

std::optional<Vec2> SimRig::foot_position_m() const {
  if (!leg_) return std::nullopt;
  return leg_->foot_position_m(leg_state_.q_rad);
}

}  // namespace focrt::sim
