// MotorPlant: one simulated motor as firmware sees it through its hardware layer. It combines the average
// inverter, the PMSM (with its winding thermal node) and the sensors, advances one PWM period at a time and
// exposes the readings a current-sampling ISR takes at the period boundary (the centre of the low-side zero
// vector, where the sampled current equals the period-average current of the average model). It also
// carries the fault-injection knobs the firmware tests need: bus sag/surge, a phase-to-phase short across
// the inverter output, a corrupted current measurement, encoder faults, ambient and hot-start temperature.
// It never runs control: duties come from outside.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "focrt/motor/frames.hpp"
#include "focrt/motor/inverter.hpp"
#include "focrt/motor/params.hpp"
#include "focrt/motor/pmsm.hpp"
#include "focrt/motor/sensors.hpp"

namespace focrt::motor {

template <typename T = double>
struct PlantConfig {
  MotorParams<T> motor{};
  InverterParams<T> inverter{};
  CurrentAdcParams<T> current_adc{};
  EncoderParams<T> encoder{};
  BusVoltageSensorParams<T> bus_sensor{};
  TemperatureSensorParams<T> temperature_sensor{};
  T pwm_frequency_Hz{T(40000)};
  int substeps{8};
};

template <typename T = double>
class MotorPlant {
 public:
  explicit MotorPlant(const PlantConfig<T>& c)
      : cfg_(c),
        motor_(c.motor),
        inverter_(c.inverter),
        adc_(c.current_adc),
        encoder_(c.encoder),
        bus_sensor_(c.bus_sensor),
        temp_sensor_(c.temperature_sensor) {}

  const PlantConfig<T>& config() const { return cfg_; }
  T pwm_period_s() const { return T(1) / cfg_.pwm_frequency_Hz; }

  // Advances one PWM period with these duties (held for the whole period) and gate state. vbus_V is the bus
  // the supply presents unless a bus override is active.
  // leg_enabled false releases that leg (both switches off) while the others switch, as six-step does.
  const InverterOutputs<T>& step_pwm_period(const Abc<T>& duties, GateState gates, T vbus_V, T load_torque_Nm,
                                            int substeps,
                                            typename Inverter<T>::LegMask leg_enabled = {true, true, true}) {
    vbus_V_ = bus_override_active_ ? bus_override_V_ : vbus_V;
    gates_ = gates;
    last_ =
        inverter_.step(motor_, duties, gates, vbus_V_, load_torque_Nm, pwm_period_s(), substeps, leg_enabled);
    if (short_active_ && gates == GateState::kEnabled) {
      // Stiff legs: the short carries (v_x0 - v_y0) / R between the two legs and does not change the
      // motor's terminal voltages; the supply delivers the extra power it dissipates.
      const T i_sc =
          (frames::at(last_.pole_V, short_.x) - frames::at(last_.pole_V, short_.y)) / short_.resistance_ohm;
      if (vbus_V_ != T(0)) {
        last_.bus_current_A += i_sc * i_sc * short_.resistance_ohm / vbus_V_;
      }
    }
    ++period_count_;
    return last_;
  }
  const InverterOutputs<T>& step_pwm_period(const Abc<T>& duties, GateState gates, T vbus_V,
                                            T load_torque_Nm) {
    return step_pwm_period(duties, gates, vbus_V, load_torque_Nm, cfg_.substeps);
  }

  // Leg currents as the shunts see them now: motor phase currents plus any short-circuit current.
  Abc<T> leg_current_A() const {
    Abc<T> i = motor_.current_abc();
    if (short_active_ && gates_ == GateState::kEnabled) {
      const T i_sc =
          (frames::at(last_.pole_V, short_.x) - frames::at(last_.pole_V, short_.y)) / short_.resistance_ohm;
      frames::at(i, short_.x) += i_sc;
      frames::at(i, short_.y) -= i_sc;
    }
    return i;
  }

  // Sensor reads (RT: these are what the SIL hardware layer returns to the ISR).
  CurrentSample<T> sample_currents() {
    Abc<T> i = leg_current_A();
    for (int x = 0; x < 3; ++x) {
      frames::at(i, x) = frames::at(current_scale_, x) * frames::at(i, x) + frames::at(current_offset_A_, x);
    }
    return adc_.sample(i);
  }
  EncoderSample<T> sample_encoder() { return encoder_.sample(motor_.state()); }
  BusVoltageSample<T> sample_bus_voltage() { return bus_sensor_.sample(vbus_V_); }
  T sample_winding_temp_C() { return temp_sensor_.sample(motor_.winding_temp_C()); }

  // Fault injection.
  void override_bus_voltage(std::optional<T> vbus_V) {
    bus_override_active_ = vbus_V.has_value();
    bus_override_V_ = vbus_V.value_or(T(0));
    if (bus_override_active_) vbus_V_ = bus_override_V_;
  }
  // Short between the outputs of legs x and y (0 = a .. 2 = c) through resistance_ohm; std::nullopt clears.
  // Modelled with the gates enabled only (stiff legs); with gates off or braking it has no effect here.
  void inject_phase_short(int x, int y, T resistance_ohm) {
    short_ = Short{x, y, resistance_ohm};
    short_active_ = true;
  }
  void clear_phase_short() { short_active_ = false; }
  // Measured current = scale * true + offset, per phase, before the ADC (a failing shunt or amplifier).
  void set_current_measurement_fault(const Abc<T>& scale, const Abc<T>& offset_A) {
    current_scale_ = scale;
    current_offset_A_ = offset_A;
  }
  void clear_current_measurement_fault() {
    current_scale_ = {T(1), T(1), T(1)};
    current_offset_A_ = {};
  }
  void set_ambient_C(T t) { motor_.set_ambient_C(t); }
  void set_winding_temp_C(T t) { motor_.set_winding_temp_C(t); }

  // Parts.
  Pmsm<T>& motor() { return motor_; }
  const Pmsm<T>& motor() const { return motor_; }
  Inverter<T>& inverter() { return inverter_; }
  Encoder<T>& encoder() { return encoder_; }
  CurrentAdc<T>& current_adc() { return adc_; }
  const InverterOutputs<T>& last_period() const { return last_; }
  T bus_voltage_V() const { return vbus_V_; }
  std::uint64_t period_count() const { return period_count_; }
  T time_s() const { return static_cast<T>(period_count_) * pwm_period_s(); }

 private:
  struct Short {
    int x{0};
    int y{1};
    T resistance_ohm{T(1)};
  };

  PlantConfig<T> cfg_;
  Pmsm<T> motor_;
  Inverter<T> inverter_;
  CurrentAdc<T> adc_;
  Encoder<T> encoder_;
  BusVoltageSensor<T> bus_sensor_;
  TemperatureSensor<T> temp_sensor_;
  InverterOutputs<T> last_{};
  GateState gates_{GateState::kDisabled};
  T vbus_V_{};
  // Plain flags rather than std::optional members: arm-none-eabi-gcc 12 warns maybe-uninitialized on them.
  bool bus_override_active_{false};
  T bus_override_V_{};
  bool short_active_{false};
  Short short_{};
  Abc<T> current_scale_{T(1), T(1), T(1)};
  Abc<T> current_offset_A_{};
  std::uint64_t period_count_{0};
};

}  // namespace focrt::motor
