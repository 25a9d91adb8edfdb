// The command the main loop (later the CAN register server) hands to the ISR through the double buffer,
// and the status the ISR publishes back. Plain structs, units in the names, moteus semantics: positions in
// output revolutions, NaN position = velocity mode, NaN maximum torque / limits = the configured default.
// Controller state lives in the status so telemetry logs it for free. Neither struct holds logic.
#pragma once

#include <cstdint>
#include <limits>

#include "focrt/fw/modes.hpp"

namespace focrt::fw {

template <typename T>
struct ServoCommand {
  static constexpr T kNaN = std::numeric_limits<T>::quiet_NaN();

  Mode mode = Mode::kStopped;
  // kCurrent
  T i_d_A = T(0);
  T i_q_A = T(0);
  // kVoltageDq
  T v_d_V = T(0);
  T v_q_V = T(0);
  // kPosition (and velocity / impedance through it)
  T position_rev = kNaN;  // NaN: hold velocity from wherever the setpoint is
  T velocity_rev_s = T(0);
  T feedforward_Nm = T(0);
  T kp_scale = T(1);
  T kd_scale = T(1);
  T max_torque_Nm = kNaN;         // NaN: the current limit's torque
  T velocity_limit_rev_s = kNaN;  // NaN: servo.default_velocity_limit
  T accel_limit_rev_s2 = kNaN;    // NaN: servo.default_accel_limit
  // Watchdog: negative = servo.default_timeout_s, NaN = off, else seconds.
  T watchdog_timeout_s = T(-1);

  template <class A>
  void serialize(A* a) {
    a->visit("mode", &mode);
    a->visit("i_d_A", &i_d_A);
    a->visit("i_q_A", &i_q_A);
    a->visit("v_d_V", &v_d_V);
    a->visit("v_q_V", &v_q_V);
    a->visit("position_rev", &position_rev);
    a->visit("velocity_rev_s", &velocity_rev_s);
    a->visit("feedforward_Nm", &feedforward_Nm);
    a->visit("kp_scale", &kp_scale);
    a->visit("kd_scale", &kd_scale);
    a->visit("max_torque_Nm", &max_torque_Nm);
    a->visit("velocity_limit_rev_s", &velocity_limit_rev_s);
    a->visit("accel_limit_rev_s2", &accel_limit_rev_s2);
    a->visit("watchdog_timeout_s", &watchdog_timeout_s);
  }
};

template <typename T>
struct ServoStatus {
  Mode mode = Mode::kStopped;
  Fault fault = Fault::kNone;
  Limit limit = Limit::kNone;  // the last non-fatal limit active this period
  std::uint8_t gates = 0;      // Gates value applied this period
  bool trajectory_complete = false;
  std::uint32_t isr_count = 0;
  std::uint32_t fault_isr_count = 0;  // isr_count when the fault latched
  std::uint32_t isr_cycles = 0;       // cycles the previous ISR step took (HAL timing)
  T position_rev = T(0);
  T velocity_rev_s = T(0);
  T torque_Nm = T(0);  // Kt·i_q measured
  T i_d_A = T(0);
  T i_q_A = T(0);
  T i_d_ref_A = T(0);
  T i_q_ref_A = T(0);
  T v_d_V = T(0);
  T v_q_V = T(0);
  T vbus_V = T(0);
  T temperature_C = T(0);                 // measured
  T motor_temperature_estimate_C = T(0);  // thermal model (main loop)
  T current_limit_A = T(0);               // after derating and the I²t budget
  T control_position_rev = T(0);          // trajectory setpoint
  T control_velocity_rev_s = T(0);
  T torque_cmd_Nm = T(0);  // position law output
  T id_field_weakening_A = T(0);

  template <class A>
  void serialize(A* a) {
    a->visit("mode", &mode);
    a->visit("fault", &fault);
    a->visit("limit", &limit);
    a->visit("gates", &gates);
    a->visit("trajectory_complete", &trajectory_complete);
    a->visit("isr_count", &isr_count);
    a->visit("fault_isr_count", &fault_isr_count);
    a->visit("isr_cycles", &isr_cycles);
    a->visit("position_rev", &position_rev);
    a->visit("velocity_rev_s", &velocity_rev_s);
    a->visit("torque_Nm", &torque_Nm);
    a->visit("i_d_A", &i_d_A);
    a->visit("i_q_A", &i_q_A);
    a->visit("i_d_ref_A", &i_d_ref_A);
    a->visit("i_q_ref_A", &i_q_ref_A);
    a->visit("v_d_V", &v_d_V);
    a->visit("v_q_V", &v_q_V);
    a->visit("vbus_V", &vbus_V);
    a->visit("temperature_C", &temperature_C);
    a->visit("motor_temperature_estimate_C", &motor_temperature_estimate_C);
    a->visit("current_limit_A", &current_limit_A);
    a->visit("control_position_rev", &control_position_rev);
    a->visit("control_velocity_rev_s", &control_velocity_rev_s);
    a->visit("torque_cmd_Nm", &torque_cmd_Nm);
    a->visit("id_field_weakening_A", &id_field_weakening_A);
  }
};

}  // namespace focrt::fw
