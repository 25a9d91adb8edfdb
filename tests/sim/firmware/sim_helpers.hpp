// Shared set-up for the SIL firmware tests: an X4114-class motor on a 24 V bus at 40 kHz, the servo
// configured from the same parameters (as a commissioned controller would be).
#pragma once

#include <cmath>
#include <memory>

#include "focrt/fw/sil/sil_controller.hpp"
#include "focrt/motor/presets.hpp"

namespace focrt::fw::test {

template <typename T = double>
struct Rig {
  motor::PlantConfig<T> plant;
  ServoConfig<T> servo;
};

template <typename T = double>
Rig<T> x4114_rig() {
  Rig<T> r;
  r.plant = sil::plant_config_for(motor::x4114_class<T>());
  r.servo = sil::servo_config_for(r.plant);
  return r;
}

template <typename T = double>
std::unique_ptr<sil::SilController<T>> make(const Rig<T>& r, sil::SilOptions<T> opt = {}) {
  return std::make_unique<sil::SilController<T>>(r.plant, r.servo, opt);
}

// A command in `mode` with the watchdog off (NaN timeout): the simulated tests command once and run on.
template <typename T>
ServoCommand<T> untimed_cmd(Mode mode) {
  ServoCommand<T> c;
  c.mode = mode;
  c.watchdog_timeout_s = std::numeric_limits<T>::quiet_NaN();
  return c;
}

template <typename T>
ServoCommand<T> current_cmd(T id, T iq) {
  ServoCommand<T> c = untimed_cmd<T>(Mode::kCurrent);
  c.i_d_A = id;
  c.i_q_A = iq;
  return c;
}

template <typename T>
ServoCommand<T> position_cmd(T pos, T vel) {
  ServoCommand<T> c = untimed_cmd<T>(Mode::kPosition);
  c.position_rev = pos;
  c.velocity_rev_s = vel;
  return c;
}

template <typename T>
ServoCommand<T> stop_cmd() {
  return ServoCommand<T>{};
}

}  // namespace focrt::fw::test
