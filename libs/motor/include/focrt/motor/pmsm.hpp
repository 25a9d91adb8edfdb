// PMSM plant in the rotor (dq) frame: R, Ld, Lq, flux linkage, cross-coupling and back-EMF, rotor inertia,
// viscous and Coulomb friction (with a stick/slip treatment so the speed never chatters around zero),
// external load torque and a lumped winding temperature that sets R. Integrated by classical RK4 at
// sub-steps; the applied voltage is given in the stationary frame (what an inverter produces), and is turned
// into dq at every RK4 stage from that stage's rotor angle. Accuracy is measured in tests/unit/motor and
// stated in docs/motor-model.md. This unit models the machine only: it never knows about PWM, gates or
// sensors, and never uses libs/foc (tests of the controller against it must be independent computation).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "focrt/motor/frames.hpp"
#include "focrt/motor/params.hpp"

namespace focrt::motor {

template <typename T = double>
struct PmsmState {
  T id_A{};
  T iq_A{};
  T omega_mech_rad_s{};
  T theta_mech_rad{};  // kept in [0, 2 pi) so float keeps its resolution; whole turns counted below
  std::int64_t mech_turns{};
};

// Unwrapped mechanical angle (multi-turn position).
template <typename T>
T theta_mech_unwrapped_rad(const PmsmState<T>& s) {
  return static_cast<T>(s.mech_turns) * T(2) * std::numbers::pi_v<T> + s.theta_mech_rad;
}

template <typename T = double>
class Pmsm {
 public:
  explicit Pmsm(const MotorParams<T>& params)
      : p_(params), ambient_C_(params.ambient_C), winding_temp_C_(params.ambient_C) {
    resistance_ohm_ = resistance_at(p_, winding_temp_C_);
  }

  const MotorParams<T>& params() const { return p_; }
  const PmsmState<T>& state() const { return s_; }
  // Any theta_mech_rad is accepted; it is folded into [0, 2 pi) with the whole turns added to mech_turns.
  void set_state(const PmsmState<T>& s) {
    s_ = s;
    const T two_pi = T(2) * std::numbers::pi_v<T>;
    const T turns = std::floor(s_.theta_mech_rad / two_pi);
    s_.theta_mech_rad -= turns * two_pi;
    s_.mech_turns += static_cast<std::int64_t>(turns);
    wrap_theta();
  }

  // Infinite-inertia mode: the rotor turns at exactly this speed whatever the torque (a dynamometer).
  void lock_speed(T omega_mech_rad_s) {
    locked_ = true;
    locked_omega_ = omega_mech_rad_s;
    s_.omega_mech_rad_s = omega_mech_rad_s;
  }
  void unlock_speed() { locked_ = false; }
  bool speed_locked() const { return locked_; }

  T winding_temp_C() const { return winding_temp_C_; }
  void set_winding_temp_C(T t) {
    winding_temp_C_ = t;
    resistance_ohm_ = resistance_at(p_, t);
  }
  T ambient_C() const { return ambient_C_; }
  void set_ambient_C(T t) { ambient_C_ = t; }
  T resistance_ohm() const { return resistance_ohm_; }

  // Integrates dt_s with a stationary-frame phase voltage held constant (average model of one PWM
  // period), split into `substeps` RK4 steps, then advances the winding temperature over dt_s.
  void step(const AlphaBeta<T>& v, T load_torque_Nm, T dt_s, int substeps) {
    const int n = substeps < 1 ? 1 : substeps;
    const T h = dt_s / static_cast<T>(n);
    for (int k = 0; k < n; ++k) substep([&v](const PmsmState<T>&) { return v; }, load_torque_Nm, h);
    update_thermal();
  }
  // Phase-to-star voltages; any common-mode part is dropped, as a floating star point does.
  void step(const Abc<T>& v_phase, T load_torque_Nm, T dt_s, int substeps) {
    step(frames::to_alpha_beta(v_phase), load_torque_Nm, dt_s, substeps);
  }

  // One RK4 step of h seconds. `voltage(stage_state)` returns the stationary-frame voltage at each stage,
  // so a terminal condition that depends on the state (an open phase, see inverter.hpp) is honoured inside
  // the step. The friction regime (stuck, or sliding in one direction) is fixed for the step from its start.
  template <class VoltageFn>
  void substep(VoltageFn&& voltage, T load_torque_Nm, T h) {
    const T p_cu0 = copper_loss_W();
    int dir = 0;  // friction direction: +1/-1 sliding, 0 stuck
    const bool locked = locked_;
    if (locked) {
      s_.omega_mech_rad_s = locked_omega_;
    } else if (s_.omega_mech_rad_s > T(0)) {
      dir = 1;
    } else if (s_.omega_mech_rad_s < T(0)) {
      dir = -1;
    } else {
      const T drive = electrical_torque(s_.id_A, s_.iq_A) - load_torque_Nm;
      if (drive > p_.coulomb_Nm) dir = 1;
      if (drive < -p_.coulomb_Nm) dir = -1;
    }
    const bool stuck = !locked && dir == 0;
    auto f = [&](const PmsmState<T>& x) {
      const Dq<T> di = current_derivative(x, voltage(x));
      T dw = T(0);
      if (!locked && !stuck) {
        dw = (electrical_torque(x.id_A, x.iq_A) - p_.viscous_Nms_rad * x.omega_mech_rad_s -
              p_.coulomb_Nm * static_cast<T>(dir) - load_torque_Nm) /
             p_.inertia_kgm2;
      }
      return PmsmState<T>{di.d, di.q, dw, x.omega_mech_rad_s, 0};
    };
    const PmsmState<T> k1 = f(s_);
    const PmsmState<T> k2 = f(add(s_, k1, h * T(0.5)));
    const PmsmState<T> k3 = f(add(s_, k2, h * T(0.5)));
    const PmsmState<T> k4 = f(add(s_, k3, h));
    const T w = h / T(6);
    s_.id_A += w * (k1.id_A + T(2) * k2.id_A + T(2) * k3.id_A + k4.id_A);
    s_.iq_A += w * (k1.iq_A + T(2) * k2.iq_A + T(2) * k3.iq_A + k4.iq_A);
    s_.omega_mech_rad_s += w * (k1.omega_mech_rad_s + T(2) * k2.omega_mech_rad_s +
                                T(2) * k3.omega_mech_rad_s + k4.omega_mech_rad_s);
    s_.theta_mech_rad +=
        w * (k1.theta_mech_rad + T(2) * k2.theta_mech_rad + T(2) * k3.theta_mech_rad + k4.theta_mech_rad);
    // Coulomb friction cannot reverse the motion it opposes: a sign change inside the step means the rotor
    // stopped in it, and it stays stopped until the drive torque exceeds the friction (next step decides).
    if (!locked && dir != 0 && s_.omega_mech_rad_s * static_cast<T>(dir) < T(0)) s_.omega_mech_rad_s = T(0);
    wrap_theta();
    copper_energy_J_ += T(0.5) * h * (p_cu0 + copper_loss_W());
    thermal_time_s_ += h;
  }

  // Advances the winding temperature over the time integrated since the last call, with that interval's
  // mean copper loss (exact solution of C dT/dt = P - (T - T_amb)/R_th for constant P), and updates R.
  void update_thermal() {
    if (thermal_time_s_ <= T(0)) return;
    const T p_mean = copper_energy_J_ / thermal_time_s_;
    const T rth = p_.thermal_resistance_K_W;
    const T c = p_.thermal_capacity_J_K;
    if (rth <= T(0)) {
      set_winding_temp_C(ambient_C_);
    } else {
      const T t_ss = ambient_C_ + p_mean * rth;
      if (c <= T(0)) {
        set_winding_temp_C(t_ss);
      } else {
        set_winding_temp_C(t_ss + (winding_temp_C_ - t_ss) * std::exp(-thermal_time_s_ / (c * rth)));
      }
    }
    copper_energy_J_ = T(0);
    thermal_time_s_ = T(0);
  }

  // dq current derivative for a state and a stationary-frame voltage (the machine's electrical equations).
  Dq<T> current_derivative(const PmsmState<T>& x, const AlphaBeta<T>& v) const {
    const T theta_e = static_cast<T>(p_.pole_pairs) * x.theta_mech_rad;
    const T omega_e = static_cast<T>(p_.pole_pairs) * x.omega_mech_rad_s;
    const Dq<T> vdq = frames::to_dq(v, theta_e);
    return {(vdq.d - resistance_ohm_ * x.id_A + omega_e * p_.lq_H * x.iq_A) / p_.ld_H,
            (vdq.q - resistance_ohm_ * x.iq_A - omega_e * (p_.ld_H * x.id_A + p_.flux_linkage_Wb)) / p_.lq_H};
  }

  T electrical_torque(T id, T iq) const {
    return T(1.5) * static_cast<T>(p_.pole_pairs) * (p_.flux_linkage_Wb * iq + (p_.ld_H - p_.lq_H) * id * iq);
  }

  // Observables.
  T theta_elec_rad() const { return frames::wrap_two_pi(static_cast<T>(p_.pole_pairs) * s_.theta_mech_rad); }
  T theta_mech_rad() const { return s_.theta_mech_rad; }
  T theta_mech_unwrapped_rad() const { return ::focrt::motor::theta_mech_unwrapped_rad(s_); }
  T omega_elec_rad_s() const { return static_cast<T>(p_.pole_pairs) * s_.omega_mech_rad_s; }
  Dq<T> current_dq() const { return {s_.id_A, s_.iq_A}; }
  AlphaBeta<T> current_alpha_beta() const {
    return frames::to_alpha_beta(current_dq(), static_cast<T>(p_.pole_pairs) * s_.theta_mech_rad);
  }
  Abc<T> current_abc() const { return frames::to_abc(current_alpha_beta()); }
  T torque_Nm() const { return electrical_torque(s_.id_A, s_.iq_A); }
  // Open-circuit back-EMF (PM flux only): e_dq = (0, omega_e * lambda).
  Abc<T> back_emf_abc() const {
    const Dq<T> e{T(0), omega_elec_rad_s() * p_.flux_linkage_Wb};
    return frames::to_abc(frames::to_alpha_beta(e, static_cast<T>(p_.pole_pairs) * s_.theta_mech_rad));
  }
  T back_emf_peak_V() const { return std::fabs(omega_elec_rad_s() * p_.flux_linkage_Wb); }
  T power_in_W(const AlphaBeta<T>& v) const {
    const AlphaBeta<T> i = current_alpha_beta();
    return T(1.5) * (v.alpha * i.alpha + v.beta * i.beta);
  }
  T copper_loss_W() const { return T(1.5) * resistance_ohm_ * (s_.id_A * s_.id_A + s_.iq_A * s_.iq_A); }
  T airgap_power_W() const { return torque_Nm() * s_.omega_mech_rad_s; }
  T friction_loss_W() const {
    const T w = s_.omega_mech_rad_s;
    return p_.viscous_Nms_rad * w * w + p_.coulomb_Nm * std::fabs(w);
  }
  T magnetic_energy_J() const {
    return T(0.75) * (p_.ld_H * s_.id_A * s_.id_A + p_.lq_H * s_.iq_A * s_.iq_A);
  }
  T kinetic_energy_J() const { return T(0.5) * p_.inertia_kgm2 * s_.omega_mech_rad_s * s_.omega_mech_rad_s; }

 private:
  void wrap_theta() {
    const T two_pi = T(2) * std::numbers::pi_v<T>;
    while (s_.theta_mech_rad >= two_pi) {
      s_.theta_mech_rad -= two_pi;
      ++s_.mech_turns;
    }
    while (s_.theta_mech_rad < T(0)) {
      s_.theta_mech_rad += two_pi;
      --s_.mech_turns;
    }
  }

  static PmsmState<T> add(const PmsmState<T>& x, const PmsmState<T>& k, T h) {
    return {x.id_A + h * k.id_A, x.iq_A + h * k.iq_A, x.omega_mech_rad_s + h * k.omega_mech_rad_s,
            x.theta_mech_rad + h * k.theta_mech_rad, x.mech_turns};
  }

  MotorParams<T> p_;
  PmsmState<T> s_{};
  bool locked_{false};
  T locked_omega_{};
  T ambient_C_;
  T winding_temp_C_;
  T resistance_ohm_{};
  T copper_energy_J_{};
  T thermal_time_s_{};
};

}  // namespace focrt::motor
