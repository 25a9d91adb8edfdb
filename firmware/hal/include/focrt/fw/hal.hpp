// The hardware layer the servo is written against, and nothing more: PWM duties and gate state, the ADC
// sample of one period (phase currents, bus voltage, temperature), the encoder count, and the ISR timing
// the timer hardware measures. A board (or the SIL plant) supplies a type satisfying `Hal<H, T>`; the servo
// takes it as a template parameter, so the ISR makes no virtual calls (moteus' BldcServoControl<Impl>).
// This header must never contain control logic, and a HAL must never decide anything a fault depends on:
// it reports, the servo decides.
#pragma once

#include <concepts>
#include <cstdint>

namespace focrt::fw {

// What the three half-bridges do. kOff = all gates off (freewheel through the body diodes, the safe state);
// kOn = switching at the written duties; kBrake = all low sides on (active short), only when commanded.
enum class Gates : std::uint8_t { kOff = 0, kOn = 1, kBrake = 2 };

template <typename T>
struct PhaseDuties {
  T a = T(0.5);  // fraction of the period the high side of leg a is on, [0, 1]
  T b = T(0.5);
  T c = T(0.5);
};

// One ADC conversion, sampled at the centre of the low-side zero vector of the period that just ended.
template <typename T>
struct AdcSample {
  T i_a_A = T(0);  // phase currents, positive into the motor
  T i_b_A = T(0);
  T i_c_A = T(0);
  T vbus_V = T(0);
  T temperature_C = T(0);  // winding / FET sensor nearest the motor
};

struct EncoderSample {
  std::uint32_t count = 0;  // 0 .. counts_per_rev − 1, latched with the ADC sample
  bool valid = false;       // false: no answer / CRC / magnet error (encoder loss)
};

// Timer-side view of the control ISR, measured by the hardware (cycle counter, update-event flag).
struct IsrTiming {
  std::uint32_t cycles_used_last = 0;   // cycles the previous ISR step took
  std::uint32_t cycles_since_last = 0;  // cycles between the previous ISR entry and this one; 0 = unknown
  std::uint32_t cycles_per_period = 0;  // nominal PWM period in cycles; 0 = no timing check
  bool overrun = false;                 // a PWM update event arrived while the previous step was running
};

template <class H, typename T>
concept Hal = requires(H& h, const H& ch, const PhaseDuties<T>& d, Gates g, T rate_Hz) {
  // Main loop (configuration).
  { h.set_pwm_rate_Hz(rate_Hz) } -> std::same_as<void>;
  { ch.encoder_counts_per_rev() } -> std::convertible_to<std::uint32_t>;
  // ISR.
  { h.isr_read_adc() } -> std::same_as<AdcSample<T>>;
  { h.isr_read_encoder() } -> std::same_as<EncoderSample>;
  { h.isr_timing() } -> std::same_as<IsrTiming>;
  { h.isr_set_duties(d) } -> std::same_as<void>;  // latched at the next PWM update event
  { h.isr_set_gates(g) } -> std::same_as<void>;   // kOff acts at once (the safe state needs no timer)
};

}  // namespace focrt::fw
