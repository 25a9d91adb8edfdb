// One simulated motor controller: the firmware servo on the SIL hardware layer, closed around the libs/motor
// plant. step() is one PWM period in simulated time — sensors latched at the boundary, the ISR step, the
// plant advanced over the period with the duties of the previous ISR, the update event — and the main loop's
// poll() runs every `poll_divider` periods. Time is counted in ISR periods, never wall time. Used by the sim
// tests, the benchmarks, the simulated robot and (float32) the Cortex-M4F self-test. It never reaches into
// the servo's internals: commands in, status out, plant knobs for faults.
#pragma once

#include <cstdint>

#include "focrt/fw/servo.hpp"
#include "focrt/fw/sil/sil_hal.hpp"
#include "focrt/motor/plant.hpp"

namespace focrt::fw::sil {

template <typename T>
struct SilOptions {
  T vbus_V = T(24);
  int substeps = 1;  // RK4 steps per PWM period
  T main_loop_rate_Hz = T(1000);
};

template <typename T>
class SilController {
 public:
  using ServoType = Servo<SilHal<T>, T>;

  // The plant runs at its own pwm_frequency_Hz; the servo is configured with servo_cfg (a different
  // servo.pwm_rate_hz shows up as a timing violation, as it would on hardware).
  SilController(const motor::PlantConfig<T>& plant_cfg, const ServoConfig<T>& servo_cfg,
                const SilOptions<T>& opt = {})
      : plant_(plant_cfg), hal_(plant_), servo_(hal_), opt_(opt) {
    configured_ = servo_.configure(servo_cfg);
    // Power-up: one period with the gates off so the bus is live before the first ISR samples it.
    plant_.step_pwm_period(hal_.applied_duty(), motor::GateState::kDisabled, opt_.vbus_V, T(0), 1);
    const T div = plant_cfg.pwm_frequency_Hz / opt.main_loop_rate_Hz;
    poll_divider_ = div < T(1) ? 1u : static_cast<std::uint32_t>(div + T(0.5));
    poll_dt_s_ = T(poll_divider_) / plant_cfg.pwm_frequency_Hz;
  }
  SilController(const SilController&) = delete;
  SilController& operator=(const SilController&) = delete;

  bool configured() const { return configured_; }

  // One PWM period.
  void step() {
    NullTimer t;
    step_timed(t);
  }
  // One PWM period with the ISR step alone bracketed by timer.begin() / timer.end() (instruction counts
  // on the Cortex-M4F self-test).
  template <class Timer>
  void step_timed(Timer& timer) {
    hal_.latch_samples();
    timer.begin();
    servo_.isr_step();
    timer.end();
    plant_.step_pwm_period(hal_.applied_duty(), hal_.applied_gate_state(), opt_.vbus_V, load_torque_Nm_,
                           opt_.substeps);
    hal_.update_event();
    ++periods_;
    if (periods_ % poll_divider_ == 0) servo_.poll(poll_dt_s_);
  }
  struct NullTimer {
    void begin() {}
    void end() {}
  };

  void run(std::uint32_t periods) {
    for (std::uint32_t i = 0; i < periods; ++i) step();
  }
  std::uint32_t periods_for(T seconds) const {
    return static_cast<std::uint32_t>(seconds * plant_.config().pwm_frequency_Hz + T(0.5));
  }
  void run_for(T seconds) { run(periods_for(seconds)); }

  void command(const ServoCommand<T>& c) { servo_.command(c); }
  ServoStatus<T> status() const { return servo_.status(); }

  void set_load_torque_Nm(T t) { load_torque_Nm_ = t; }
  void set_vbus_V(T v) { opt_.vbus_V = v; }
  T load_torque_Nm() const { return load_torque_Nm_; }

  ServoType& servo() { return servo_; }
  motor::MotorPlant<T>& plant() { return plant_; }
  SilHal<T>& hal() { return hal_; }
  std::uint64_t periods() const { return periods_; }
  T time_s() const { return T(periods_) / plant_.config().pwm_frequency_Hz; }
  // Rotor position of the plant in output revolutions (truth, for tests).
  T true_position_rev() const {
    const auto& s = plant_.motor().state();
    return T(s.mech_turns) + s.theta_mech_rad / (T(2) * foc::kPi<T>);
  }
  T true_velocity_rev_s() const { return plant_.motor().state().omega_mech_rad_s / (T(2) * foc::kPi<T>); }

 private:
  motor::MotorPlant<T> plant_;
  SilHal<T> hal_;
  ServoType servo_;
  SilOptions<T> opt_;
  bool configured_ = false;
  T load_torque_Nm_ = T(0);
  std::uint32_t poll_divider_ = 40;
  T poll_dt_s_ = T(0.001);
  std::uint64_t periods_ = 0;
};

// A plant configuration for a motor preset: the current ADC's range covers the overcurrent trip with margin
// (otherwise the ADC would saturate below the trip and the comparator model could never fire).
template <typename T>
motor::PlantConfig<T> plant_config_for(const motor::MotorParams<T>& m, T pwm_rate_Hz = T(40000)) {
  motor::PlantConfig<T> p;
  p.motor = m;
  p.pwm_frequency_Hz = pwm_rate_Hz;
  p.current_adc.full_scale_A = T(2) * m.peak_current_A;
  return p;
}

// Plant and servo configurations that describe the same motor (test and simulation convenience).
template <typename T>
ServoConfig<T> servo_config_for(const motor::PlantConfig<T>& p) {
  ServoConfig<T> c;
  c.pwm_rate_Hz = p.pwm_frequency_Hz;
  c.motor_poles = 2 * p.motor.pole_pairs;
  c.motor_resistance_ohm = p.motor.resistance_ohm;
  c.motor_inductance_H = p.motor.lq_H;
  c.motor_kv_rpm_V = motor::kv_rpm_V(p.motor);
  c.motor_thermal_capacity_J_K = p.motor.thermal_capacity_J_K;
  c.motor_thermal_resistance_K_W = p.motor.thermal_resistance_K_W;
  c.motor_ambient_C = p.motor.ambient_C;
  c.encoder_cpr = p.encoder.counts_per_rev;
  c.encoder_offset_rev = p.encoder.offset_mech_rad / (T(2) * foc::kPi<T>);
  c.max_current_A = p.motor.continuous_current_A;
  c.peak_current_A = p.motor.peak_current_A;
  c.peak_time_s = p.motor.peak_time_s;
  return c;
}

}  // namespace focrt::fw::sil
