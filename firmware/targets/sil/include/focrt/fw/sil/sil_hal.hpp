// The servo's hardware layer backed by the libs/motor plant (software in the loop). It latches the sensor
// readings at each period boundary, holds the duties the ISR writes until the next update event (the
// one-period delay between sampling and applying of a real centre-aligned PWM timer), and applies "gates
// off" at once, as a real driver's enable pin does. A notional timer clock gives the ISR timing, with knobs
// to inject an overrun or a mistimed period. It never decides anything: the servo does.
#pragma once

#include <cstdint>

#include "focrt/fw/hal.hpp"
#include "focrt/motor/plant.hpp"

namespace focrt::fw::sil {

template <typename T>
class SilHal {
 public:
  static constexpr std::uint32_t kTimerClockHz = 170'000'000;  // notional MCU clock for the cycle figures

  explicit SilHal(motor::MotorPlant<T>& plant) : plant_(plant) {
    plant_period_cycles_ = cycles_for_rate(plant.config().pwm_frequency_Hz);
    servo_period_cycles_ = plant_period_cycles_;
  }

  // --- Hal concept: main loop.
  void set_pwm_rate_Hz(T rate_Hz) { servo_period_cycles_ = cycles_for_rate(rate_Hz); }
  std::uint32_t encoder_counts_per_rev() const { return plant_.config().encoder.counts_per_rev; }

  // --- Hal concept: ISR.
  AdcSample<T> isr_read_adc() const { return adc_; }
  EncoderSample isr_read_encoder() const { return enc_; }
  IsrTiming isr_timing() const { return timing_; }
  void isr_set_duties(const PhaseDuties<T>& d) { pending_duty_ = {d.a, d.b, d.c}; }
  void isr_set_gates(Gates g) {
    pending_gates_ = g;
    if (g == Gates::kOff) applied_gates_ = Gates::kOff;  // the enable pin acts at once
  }

  // --- Driven by the SilController.
  // At the period boundary, before the ISR: the ADC and encoder conversions and the timer's view.
  void latch_samples() {
    const auto cs = plant_.sample_currents();
    adc_.i_a_A = cs.current_A.a;
    adc_.i_b_A = cs.current_A.b;
    adc_.i_c_A = cs.phases >= 3 ? cs.current_A.c : -(cs.current_A.a + cs.current_A.b);
    adc_.vbus_V = plant_.sample_bus_voltage().voltage_V;
    adc_.temperature_C = plant_.sample_winding_temp_C();
    const auto es = plant_.sample_encoder();
    enc_.count = es.count;
    enc_.valid = es.valid;
    timing_.cycles_per_period = servo_period_cycles_;
    timing_.cycles_since_last = plant_period_cycles_ + jitter_cycles_;
    timing_.cycles_used_last = isr_cycles_;
    timing_.overrun = isr_cycles_ > plant_period_cycles_;
    jitter_cycles_ = 0;
    isr_cycles_ = nominal_isr_cycles_;
  }
  // The update event at the end of the period: what the ISR wrote takes effect.
  void update_event() {
    applied_duty_ = pending_duty_;
    applied_gates_ = pending_gates_;
  }
  motor::GateState applied_gate_state() const {
    switch (applied_gates_) {
      case Gates::kOn:
        return motor::GateState::kEnabled;
      case Gates::kBrake:
        return motor::GateState::kBrake;
      case Gates::kOff:
        break;
    }
    return motor::GateState::kDisabled;
  }
  Gates applied_gates() const { return applied_gates_; }
  const motor::Abc<T>& applied_duty() const { return applied_duty_; }
  const AdcSample<T>& last_adc() const { return adc_; }

  // --- Fault injection (timing).
  // The next ISR step reports that the previous one took `cycles` (> one period = an overrun).
  void inject_isr_cycles(std::uint32_t cycles) { isr_cycles_ = cycles; }
  // The next period boundary arrives `cycles` late (negative: early), as a misconfigured timer would.
  void inject_period_jitter(std::int32_t cycles) { jitter_cycles_ = static_cast<std::uint32_t>(cycles); }
  // What every ISR step reports it used (the measured figure of the real target, for realism).
  void set_nominal_isr_cycles(std::uint32_t cycles) { nominal_isr_cycles_ = isr_cycles_ = cycles; }
  std::uint32_t plant_period_cycles() const { return plant_period_cycles_; }

 private:
  static std::uint32_t cycles_for_rate(T rate_Hz) {
    return static_cast<std::uint32_t>(T(kTimerClockHz) / rate_Hz + T(0.5));
  }

  motor::MotorPlant<T>& plant_;
  AdcSample<T> adc_{};
  EncoderSample enc_{};
  IsrTiming timing_{};
  motor::Abc<T> pending_duty_{T(0.5), T(0.5), T(0.5)};
  motor::Abc<T> applied_duty_{T(0.5), T(0.5), T(0.5)};
  Gates pending_gates_ = Gates::kOff;
  Gates applied_gates_ = Gates::kOff;
  std::uint32_t plant_period_cycles_ = 0;
  std::uint32_t servo_period_cycles_ = 0;
  std::uint32_t jitter_cycles_ = 0;
  std::uint32_t isr_cycles_ = 0;
  std::uint32_t nominal_isr_cycles_ = 0;
};

}  // namespace focrt::fw::sil
