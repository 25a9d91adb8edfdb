// The servo: the whole motor-control law of one axis, written against the hardware layer H (a type
// satisfying Hal<H, T>) and nothing else, so the MCU board and the SIL plant run the same code.
//   isr_step()  RT, once per PWM period: sensors → encoder/PLL → Clarke/Park → safety → watchdog → mode
//               logic → Id/Iq refs → the libs/foc FOC step (foc_step.hpp with its default policies: dq
//               current loop → delay compensation → inverse Park → SVPWM) → duties.
//   poll()      main loop: thermal model, I²t peak budget, derived values; never touches the hardware.
//   command()   main loop: hands a command to the ISR through a double buffer (swapped at a period start).
//   status()    main loop: a consistent copy of what the ISR published last.
// Faults latch, put the gates off (freewheel) in the ISR that detects them, and clear only on a stop
// command. The servo must never enable the gates in mode 0 or 1, never brake unless mode 15 is
// commanded, and never use double on the MCU (T = float there).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "focrt/control/encoder_pll.hpp"
#include "focrt/control/peak_current_limiter.hpp"
#include "focrt/control/position_law.hpp"
#include "focrt/control/scalar.hpp"
#include "focrt/control/trajectory.hpp"
#include "focrt/foc/current_loop.hpp"
#include "focrt/foc/fast_trig.hpp"
#include "focrt/foc/field_weakening.hpp"
#include "focrt/foc/foc_step.hpp"
#include "focrt/foc/thermal.hpp"
#include "focrt/foc/transforms.hpp"
#include "focrt/fw/command.hpp"
#include "focrt/fw/config.hpp"
#include "focrt/fw/derived.hpp"
#include "focrt/fw/double_buffer.hpp"
#include "focrt/fw/hal.hpp"
#include "focrt/fw/modes.hpp"

namespace focrt::fw {

template <class H, typename T = float>
requires Hal<H, T>
class Servo {
 public:
  using Modulator = foc::SvpwmDutiesModulator<T>;

  // Main loop → ISR, refreshed by poll().
  struct PollOutput {
    T current_limit_A = T(0);  // I²t budget (continuous .. peak)
    T model_derate = T(1);     // thermal-model derating scale
    T model_temperature_C = T(0);
    bool model_over_temperature = false;
  };

  explicit Servo(H& hal) : hal_(hal) { (void)configure(ServoConfig<T>{}); }
  Servo(const Servo&) = delete;  // s_ refers into this object's own status buffer
  Servo& operator=(const Servo&) = delete;

  // Not RT. Validates, derives, and hands the derived values to the ISR; false leaves everything unchanged.
  [[nodiscard]] bool configure(const ServoConfig<T>& cfg) {
    const auto d = derive(cfg);
    if (!d) return false;
    config_ = cfg;
    hal_.set_pwm_rate_Hz(cfg.pwm_rate_Hz);
    foc::ThermalConfig<T> th;
    th.resistance_ohm = cfg.motor_resistance_ohm;
    th.thermal_resistance_K_W = cfg.motor_thermal_resistance_K_W;
    th.thermal_capacity_J_K = cfg.motor_thermal_capacity_J_K;
    th.ambient_C = cfg.motor_ambient_C;
    th.derate_temperature_C = cfg.derate_temperature_C;
    th.fault_temperature_C = cfg.fault_temperature_C;
    th.ts_s = kThermalStep_s;
    const T t_prev = thermal_.temperature_C();
    thermal_.configure(th);
    if (thermal_seeded_) thermal_.reset(t_prev);
    peak_cfg_ = {cfg.max_current_A, cfg.peak_current_A, cfg.peak_time_s};
    derived_buf_.write(*d);
    push_poll_output();
    return true;
  }

  // Not RT. conf set: one key, validated against the schema and the whole configuration.
  [[nodiscard]] ConfigSetResult set_config_value(const char* key, float value) {
    ServoConfig<T> c = config_;
    const ConfigSetResult r = config_set(c, key, value);
    if (r != ConfigSetResult::kOk) return r;
    return configure(c) ? ConfigSetResult::kOk : ConfigSetResult::kOutOfRange;
  }

  const ServoConfig<T>& config() const { return config_; }
  void command(const ServoCommand<T>& cmd) { cmd_buf_.write(cmd); }
  ServoStatus<T> status() const { return status_buf_.read(); }

  // Not RT: main-loop housekeeping, dt_s since the last call.
  void poll(T dt_s) {
    const ServoStatus<T> s = status_buf_.read();
    if (!thermal_seeded_) {
      if (s.isr_count == 0) return;  // no temperature sample yet to start the model from
      thermal_.reset(s.temperature_C);
      thermal_seeded_ = true;
    }
    thermal_acc_s_ += dt_s;
    while (thermal_acc_s_ >= kThermalStep_s) {
      thermal_.update(s.i_d_A, s.i_q_A);
      thermal_acc_s_ -= kThermalStep_s;
    }
    peak_.update(peak_cfg_, std::sqrt(s.i_d_A * s.i_d_A + s.i_q_A * s.i_q_A), dt_s);
    push_poll_output();
  }

  // RT: one PWM period.
  void isr_step() {
    status_buf_.isr_begin();
    ++s_.isr_count;
    if (derived_buf_.isr_swap()) apply_derived();
    poll_buf_.isr_swap();
    const bool new_command = cmd_buf_.isr_swap();
    const DerivedParams<T>& d = derived_buf_.isr_current();
    const PollOutput& po = poll_buf_.isr_current();

    const IsrTiming timing = hal_.isr_timing();
    const AdcSample<T> adc = hal_.isr_read_adc();
    const bool encoder_ok = isr_encoder(hal_.isr_read_encoder(), d);

    // Currents in the firmware's phase frame (invert swaps b and c), measured in dq at the sampled angle.
    const T ia = adc.i_a_A;
    const T ib = d.invert ? adc.i_c_A : adc.i_b_A;
    const T ic = d.invert ? adc.i_b_A : adc.i_c_A;
    angle_.theta_rad = foc::kTwoPi<T> * electrical_turns_;
    angle_.sc = foc::fast_sin_cos_turns(electrical_turns_);
    const foc::Dq<T> i_meas = foc::isr_foc_measure(ia, ib, angle_.sc);
    s_.i_d_A = i_meas.d;
    s_.i_q_A = i_meas.q;
    s_.vbus_V = adc.vbus_V;

    if (new_command) handle_command(cmd_buf_.isr_current(), d);
    isr_safety(adc, ia, ib, ic, encoder_ok, timing, po, d);

    // Current limit: the I²t budget, derated by the worse of the thermal model and the measured temperature.
    const T measured_derate =
        adc.temperature_C <= d.derate_temperature_C
            ? T(1)
            : foc::thermal_derate_scale(adc.temperature_C, d.derate_temperature_C, d.fault_temperature_C);
    const T derate = control::min_of(po.model_derate, measured_derate);
    s_.current_limit_A = po.current_limit_A * derate;
    s_.limit = derate < T(1) ? Limit::kMotorTemperature : Limit::kNone;
    // Each mode sets the references, voltages and torque it does not drive to 0, and the driving path
    // (position_torque, run_current, output) the others.

    const ServoCommand<T>& cmd = cmd_buf_.isr_current();
    T id_cmd = T(0);
    T iq_cmd = T(0);
    bool drive_current = false;
    switch (s_.mode) {
      case Mode::kStopped:
      case Mode::kFault:
        clear_drive_status();
        gates_off();
        break;
      case Mode::kBrake:
        clear_drive_status();
        gates_ = Gates::kBrake;
        hal_.isr_set_gates(Gates::kBrake);
        break;
      case Mode::kVoltageDq: {
        const T vmax = d.current_loop.max_voltage_ratio * s_.vbus_V * foc::kInvSqrt3<T>;
        foc::Dq<T> v{cmd.v_d_V, cmd.v_q_V};
        const T mag = foc::magnitude(v);
        if (mag > vmax) {
          v = {v.d * vmax / mag, v.q * vmax / mag};
          s_.limit = Limit::kVoltage;
        }
        s_.i_d_ref_A = T(0);
        s_.i_q_ref_A = T(0);
        s_.torque_cmd_Nm = T(0);
        output(v, foc::isr_foc_output(v, angle_, s_.vbus_V, d.ts_s, d.foc_step), d);
        break;
      }
      case Mode::kCurrent:
        id_cmd = cmd.i_d_A;
        iq_cmd = cmd.i_q_A;
        s_.torque_cmd_Nm = T(0);
        drive_current = true;
        break;
      case Mode::kPosition:
      case Mode::kZeroVelocity:
      case Mode::kPositionTimeout:
        if (s_.mode == Mode::kPositionTimeout && timeout_freewheel_) {
          clear_drive_status();
          gates_off();
          break;
        }
        iq_cmd = position_torque(cmd, d) * d.inv_kt_A_Nm;
        drive_current = true;
        break;
      default:  // a mode the servo does not implement is never entered (handle_command ignores it)
        clear_drive_status();
        break;
    }
    if (drive_current) run_current(id_cmd, iq_cmd, i_meas, d);
    publish(timing, adc, po, d);
  }

 private:
  static constexpr T kThermalStep_s = T(0.001);

  void apply_derived() {
    const DerivedParams<T>& d = derived_buf_.isr_current();
    // A new motor or encoder geometry under a driving mode would make the electrical angle jump: fault 41, as
    // moteus faults when its position configuration changes while it drives (36 if the motor is unusable).
    const Geometry g{d.pole_pairs, d.invert, d.encoder_offset_rev, d.encoder_cpr};
    if (is_active(s_.mode) && s_.mode != Mode::kBrake && !(g == geometry_)) {
      enter_fault(d.motor_configured ? Fault::kConfigChanged : Fault::kMotorNotConfigured);
    }
    geometry_ = g;
    const foc::Dq<T> integ{current_loop_.pi_d().integrator(), current_loop_.pi_q().integrator()};
    current_loop_.configure(d.current_loop);
    current_loop_.reset(integ);  // a gain change is bumpless
    field_weakening_.configure(d.field_weakening);
    pll_.configure(d.encoder_cpr, d.encoder_pll_filter_Hz, d.ts_s);
    target_step_rev_ = target_velocity_rev_s_ * d.ts_s;
    advance_target_ = target_position_finite_ && target_step_rev_ != T(0);
    traj_.set_limits(limits_, d.ts_s);
    set_law_gains(cmd_buf_.isr_current(), d);
  }

  // The position law's gains with the command's scales (position mode) and the damping-only ones (zero
  // velocity, timeout: kp_scale 0, kd_scale 1, no integral), per command and configuration, not per step.
  void set_law_gains(const ServoCommand<T>& cmd, const DerivedParams<T>& d) {
    position_gains_ = control::PositionLaw<T>::scaled(d.position_gains, cmd.kp_scale, cmd.kd_scale);
    damping_gains_ = control::PositionLaw<T>::scaled(d.position_gains, T(0), T(1));
    damping_gains_.ki_Nm_rev_s = T(0);
  }

  void push_poll_output() {
    PollOutput po;
    po.current_limit_A = peak_.limit_A() > T(0) ? peak_.limit_A() : peak_cfg_.peak_A;
    po.model_derate = thermal_.derate_scale();
    po.model_temperature_C = thermal_.temperature_C();
    po.model_over_temperature = thermal_seeded_ && thermal_.temperature_C() >= config_.fault_temperature_C;
    poll_buf_.write(po);
  }

  // RT: the encoder sample through the PLL (position, velocity) and the electrical angle from the raw
  // count (no filter lag); false on a loss or a jump no real motion could make.
  [[gnu::always_inline]] bool isr_encoder(const EncoderSample& enc, const DerivedParams<T>& d) {
    bool ok = enc.valid;
    if (enc.valid) {
      if (!pll_started_) {
        pll_.reset(enc.count);
        pll_started_ = true;
      } else if (std::fabs(pll_.isr_update(enc.count)) > d.jump_threshold_rev) {
        ok = false;
      }
      if (ok) {
        // Electrical turns, not wrapped: sin/cos reduce them exactly (|e| <= the pole pairs).
        electrical_turns_ = d.pole_pairs_signed * (pll_.measured_fraction_rev() - d.encoder_offset_rev);
      }
    } else {
      pll_started_ = false;  // re-acquire from the first good sample after a loss
    }
    const T sign = d.invert ? T(-1) : T(1);
    s_.position_rev = sign * pll_.position_rev();
    s_.velocity_rev_s = sign * pll_.velocity_rev_s();
    angle_.omega_rad_s = s_.velocity_rev_s * d.rev_s_to_rad_s_e;
    return ok && pll_started_;
  }

  // RT: the fault checks in the seed's section-14 order, whenever the gates may be on, then the command
  // watchdog.
  [[gnu::always_inline]] void isr_safety(const AdcSample<T>& adc, T ia, T ib, T ic, bool encoder_ok,
                                         const IsrTiming& timing, const PollOutput& po,
                                         const DerivedParams<T>& d) {
    if (is_active(s_.mode)) {
      Fault f = Fault::kNone;
      // Each phase compared on its own so a NaN sample trips too (the comparator model).
      if (!(std::fabs(ia) <= d.trip_A && std::fabs(ib) <= d.trip_A && std::fabs(ic) <= d.trip_A)) {
        f = Fault::kMotorDriver;
      } else if (adc.temperature_C >= d.fault_temperature_C || po.model_over_temperature) {
        f = Fault::kOverTemperature;
      } else if (!(s_.vbus_V >= d.min_voltage_V)) {
        f = Fault::kUnderVoltage;
      } else if (s_.vbus_V > d.max_voltage_V) {
        f = Fault::kOverVoltage;
      } else if (!encoder_ok) {
        f = Fault::kEncoder;
      } else if (timing.overrun) {
        f = Fault::kPwmCycleOverrun;
      } else if (timing.cycles_per_period != 0 && timing.cycles_since_last != 0 &&
                 timing_off_by_more_than_a_tenth(timing)) {
        f = Fault::kTimingViolation;
      }
      if (f != Fault::kNone) enter_fault(f);
    }

    // Watchdog: commands stopped arriving.
    if (watchdog_periods_ != 0 && (s_.mode == Mode::kCurrent || s_.mode == Mode::kVoltageDq ||
                                   s_.mode == Mode::kPosition || s_.mode == Mode::kZeroVelocity)) {
      if (s_.isr_count - last_command_isr_ > watchdog_periods_) {
        // Position-family modes damp as moteus does (servo.timeout_mode); a host that stopped sending raw
        // current or voltage commands gets the seed's reaction, gates off.
        timeout_freewheel_ = !(s_.mode == Mode::kPosition || s_.mode == Mode::kZeroVelocity) ||
                             d.timeout_behaviour == TimeoutBehaviour::kFreewheel;
        s_.mode = Mode::kPositionTimeout;
        law_.reset();
      }
    }
  }

  // RT.
  void handle_command(const ServoCommand<T>& cmd, const DerivedParams<T>& d) {
    // The command's torque bound as position_torque() applies it (NaN: none beyond the current limit's).
    command_max_torque_Nm_ =
        std::isnan(cmd.max_torque_Nm) ? std::numeric_limits<T>::infinity() : std::fabs(cmd.max_torque_Nm);
    set_law_gains(cmd, d);
    if (cmd.mode == Mode::kStopped) {
      s_.mode = Mode::kStopped;
      s_.fault = Fault::kNone;
      watchdog_periods_ = 0;
      return;
    }
    // Fault and position timeout are latched until a stop.
    if (s_.mode == Mode::kFault || s_.mode == Mode::kPositionTimeout) return;
    const Mode prev = s_.mode;
    switch (cmd.mode) {
      case Mode::kVoltageDq:
      case Mode::kCurrent:
      case Mode::kPosition:
      case Mode::kZeroVelocity:
        if (!d.motor_configured) {  // as moteus: no drive without pole pairs and motor constants
          enter_fault(Fault::kMotorNotConfigured);
          return;
        }
        s_.mode = cmd.mode;
        break;
      case Mode::kBrake:
        s_.mode = cmd.mode;
        break;
      default:
        return;  // not commandable (fault, timeout) or not implemented: ignored
    }
    last_command_isr_ = s_.isr_count;
    const T timeout_s = cmd.watchdog_timeout_s < T(0) ? d.default_timeout_s : cmd.watchdog_timeout_s;
    watchdog_periods_ =
        std::isfinite(timeout_s) ? std::max<std::uint32_t>(1, std::uint32_t(timeout_s * d.pwm_rate_Hz)) : 0;
    const bool was_driving = prev == Mode::kVoltageDq || prev == Mode::kCurrent || prev == Mode::kPosition ||
                             prev == Mode::kZeroVelocity;
    if (!was_driving) {
      current_loop_.reset();
      field_weakening_.reset();
    }
    if (s_.mode == Mode::kPosition) {
      if (prev != Mode::kPosition) {
        traj_.reset(s_.position_rev, s_.velocity_rev_s);
        law_.reset();
      }
      target_position_.set(cmd.position_rev);
      target_position_finite_ = std::isfinite(cmd.position_rev);
      target_velocity_rev_s_ = std::isfinite(cmd.velocity_rev_s) ? cmd.velocity_rev_s : T(0);
      target_step_rev_ = target_velocity_rev_s_ * d.ts_s;
      advance_target_ = target_position_finite_ && target_step_rev_ != T(0);
      limits_.max_velocity_rev_s =
          std::isnan(cmd.velocity_limit_rev_s) ? d.default_velocity_limit_rev_s : cmd.velocity_limit_rev_s;
      limits_.max_acceleration_rev_s2 =
          std::isnan(cmd.accel_limit_rev_s2) ? d.default_accel_limit_rev_s2 : cmd.accel_limit_rev_s2;
      traj_.set_limits(limits_, d.ts_s);
    } else if (s_.mode == Mode::kZeroVelocity && prev != Mode::kZeroVelocity) {
      law_.reset();
    }
  }

  // RT: torque from the position / impedance law (damping only in zero-velocity and timeout modes).
  [[gnu::always_inline]] T position_torque(const ServoCommand<T>& cmd, const DerivedParams<T>& d) {
    control::PositionInput<T> in;
    in.position_rev = s_.position_rev;
    in.velocity_rev_s = s_.velocity_rev_s;
    const T current_torque_limit = s_.current_limit_A * d.kt_Nm_A;
    const control::PositionGains<T>* g = &position_gains_;
    if (s_.mode == Mode::kPosition) {
      // Adding 0 would leave the sum as it is (its carry is 0 from the command's set()).
      if (advance_target_) target_position_.add(target_step_rev_);
      const auto& sp = traj_.isr_update(target_position_.sum, target_velocity_rev_s_);
      in.position_cmd_rev = sp.position_rev;
      in.velocity_cmd_rev_s = sp.velocity_rev_s;
      in.feedforward_Nm = cmd.feedforward_Nm;
      in.max_torque_Nm = control::min_of(command_max_torque_Nm_, current_torque_limit);
    } else {
      in.position_cmd_rev = s_.position_rev;
      in.velocity_cmd_rev_s = T(0);
      g = &damping_gains_;
      in.max_torque_Nm = current_torque_limit;
    }
    const auto out = law_.isr_update_scaled(*g, in, d.ts_s);
    T torque = out.torque_Nm;
    if (out.limited) s_.limit = Limit::kMaxTorque;
    // Past the velocity limit, no torque in the direction of motion (braking is still allowed).
    if (std::fabs(s_.velocity_rev_s) > d.max_velocity_rev_s && torque * s_.velocity_rev_s > T(0)) {
      torque = T(0);
      s_.limit = Limit::kVelocity;
    }
    s_.torque_cmd_Nm = torque;
    return torque;
  }

  // RT: dq references through the limits (flux braking, field weakening, the current circle), then the
  // libs/foc step after Park: current loop, delay compensation, inverse Park, SVPWM.
  [[gnu::always_inline]] void run_current(T id_cmd, T iq_cmd, const foc::Dq<T>& i_meas,
                                          const DerivedParams<T>& d) {
    const T lim = s_.current_limit_A;
    T id = id_cmd;
    // Flux braking: bus above the threshold → d current that burns the regenerated power in the winding.
    if (s_.vbus_V > d.flux_brake_min_voltage_V) {
      id -= (s_.vbus_V - d.flux_brake_min_voltage_V) * d.inv_flux_brake_resistance_S;
      s_.limit = Limit::kFluxBraking;
    }
    if (d.field_weakening.enabled) {
      const auto fw = field_weakening_.isr_update(foc::magnitude(last_loop_v_), last_v_limit_V_, T(0));
      id += fw.id_weakening_A;
      s_.id_field_weakening_A = fw.id_weakening_A;
      if (fw.active) s_.limit = Limit::kFieldWeakening;
    } else {
      s_.id_field_weakening_A = T(0);
    }
    // Clamped to the current circle, the limit flagged when a clamp changes a value; a value inside its
    // bounds (the common case) is left as it is with one test.
    T id_ref = id;
    if (!(std::fabs(id) <= lim)) {
      id_ref = control::clamp_to(id, -lim, lim);
      if (id_ref != id) s_.limit = Limit::kCurrent;
    }
    const T iq_lim = foc::current_circle_q_limit_A(lim, id_ref);
    T iq_ref = iq_cmd;
    if (!(std::fabs(iq_cmd) <= iq_lim)) {
      iq_ref = control::clamp_to(iq_cmd, -iq_lim, iq_lim);
      if (iq_ref != iq_cmd) s_.limit = Limit::kCurrent;
    }
    // Both are within ±lim unless NaN, so their sum is NaN exactly when one of them is.
    if (std::isnan(id_ref + iq_ref)) id_ref = iq_ref = T(0);
    s_.i_d_ref_A = id_ref;
    s_.i_q_ref_A = iq_ref;
    const auto step = foc::isr_foc_current_step(current_loop_, angle_, i_meas, foc::Dq<T>{id_ref, iq_ref},
                                                s_.vbus_V, d.foc_step);
    last_loop_v_ = step.loop.v_V;
    last_v_limit_V_ = step.loop.v_limit_V;
    output(step.loop.v_V, foc::FocOutput<T, Modulator>{step.v_alpha_beta_V, step.pwm}, d);
  }

  // RT: the step's duties to the HAL (invert swaps b and c back), gates on.
  void output(const foc::Dq<T>& v, const foc::FocOutput<T, Modulator>& o, const DerivedParams<T>& d) {
    s_.v_d_V = v.d;
    s_.v_q_V = v.q;
    const foc::Abc<T>& m = o.pwm.duty;
    hal_.isr_set_duties(PhaseDuties<T>{m.a, d.invert ? m.c : m.b, d.invert ? m.b : m.c});
    gates_ = Gates::kOn;
    hal_.isr_set_gates(Gates::kOn);
  }

  // The interval between ISR entries off the nominal period by more than 10 %: with tol = period/10, since
  // lies outside [period - tol, period + tol] exactly when since + tol - period (unsigned) exceeds 2·tol.
  static bool timing_off_by_more_than_a_tenth(const IsrTiming& t) {
    const std::uint32_t tol = t.cycles_per_period / 10;
    return t.cycles_since_last + tol - t.cycles_per_period > 2 * tol;
  }

  // RT: no current references, voltages or torque command this period (a mode that does not drive).
  void clear_drive_status() {
    s_.i_d_ref_A = T(0);
    s_.i_q_ref_A = T(0);
    s_.v_d_V = T(0);
    s_.v_q_V = T(0);
    s_.torque_cmd_Nm = T(0);
  }

  void gates_off() {
    gates_ = Gates::kOff;
    hal_.isr_set_gates(Gates::kOff);
  }

  // RT: latch, and make the bridge safe in this same period.
  void enter_fault(Fault f) {
    gates_off();
    s_.mode = Mode::kFault;
    s_.fault = f;
    s_.fault_isr_count = s_.isr_count;
    watchdog_periods_ = 0;
    current_loop_.reset();
    field_weakening_.reset();
    law_.reset();
  }

  // RT: most of the status is the ISR's own state, kept in the published value itself (s_); the rest is
  // filled here, then the sequence counter closes the update.
  void publish(const IsrTiming& timing, const AdcSample<T>& adc, const PollOutput& po,
               const DerivedParams<T>& d) {
    s_.gates = static_cast<std::uint8_t>(gates_);
    s_.trajectory_complete = s_.mode == Mode::kPosition && traj_.setpoint().complete;
    s_.isr_cycles = timing.cycles_used_last;
    s_.torque_Nm = d.kt_Nm_A * s_.i_q_A;
    s_.temperature_C = adc.temperature_C;
    s_.motor_temperature_estimate_C = po.model_temperature_C;
    s_.control_position_rev = traj_.setpoint().position_rev;
    s_.control_velocity_rev_s = traj_.setpoint().velocity_rev_s;
    status_buf_.isr_end();
  }

  H& hal_;
  // ISR state, first: the FPU's loads and stores reach 1020 bytes from the object's address, so the ISR
  // addresses these members without an extra add (the configuration and the buffers come after).
  struct Geometry {  // what the electrical angle is computed from
    int pole_pairs = 0;
    bool invert = false;
    T encoder_offset_rev = T(0);
    std::uint32_t encoder_cpr = 0;
    bool operator==(const Geometry&) const = default;
  };
  Geometry geometry_{};  // of the derived values applied last
  foc::CurrentLoop<T> current_loop_{};
  foc::FieldWeakening<T> field_weakening_{};
  control::EncoderPll<T> pll_{};
  control::TrajectoryLimiter<T> traj_{};
  control::TrajectoryLimits<T> limits_{};
  control::PositionLaw<T> law_{};
  control::PositionGains<T> position_gains_{};  // set_law_gains()
  control::PositionGains<T> damping_gains_{};
  bool pll_started_ = false;
  Gates gates_ = Gates::kOff;
  std::uint32_t last_command_isr_ = 0;
  std::uint32_t watchdog_periods_ = 0;
  bool timeout_freewheel_ = false;  // what mode 11 does this time: gates off, or damping
  foc::FocAngle<T> angle_{};        // electrical angle, its sin/cos and speed, from the encoder this period
  control::CompensatedSum<T> target_position_{};  // advances at the commanded velocity
  bool target_position_finite_ = false;
  T target_velocity_rev_s_ = T(0);
  T target_step_rev_ = T(0);     // the target's advance per period: target_velocity_rev_s_ * ts
  bool advance_target_ = false;  // a finite target with a step other than 0
  T command_max_torque_Nm_ = std::numeric_limits<T>::infinity();
  T electrical_turns_ = T(0);  // electrical angle in turns, from the last good encoder sample
  foc::Dq<T> last_loop_v_{};   // the current loop's voltage and limit last period (field weakening)
  T last_v_limit_V_ = T(1);

  ServoConfig<T> config_{};
  DoubleBuffer<DerivedParams<T>> derived_buf_{};
  DoubleBuffer<ServoCommand<T>> cmd_buf_{};
  DoubleBuffer<PollOutput> poll_buf_{};
  Published<ServoStatus<T>> status_buf_{};
  // The ISR's state that is also status lives in the published value itself: no copy per step.
  ServoStatus<T>& s_ = status_buf_.isr_value();

  // Main-loop state.
  foc::ThermalModel<T> thermal_{};
  bool thermal_seeded_ = false;
  T thermal_acc_s_ = T(0);
  control::PeakCurrentLimiter<T> peak_{};
  control::PeakCurrentConfig<T> peak_cfg_{};
};

}  // namespace focrt::fw
