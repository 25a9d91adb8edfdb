// Average-value three-phase inverter driving a Pmsm over one PWM period: duties in [0, 1] and the bus voltage
// give pole voltages v_x0 = d_x * Vbus (optionally corrected for dead time by the sign of each phase
// current), the floating star point removes their mean. Three gate states: kEnabled (normal switching),
// kBrake (all low sides on: the phases are shorted together), kDisabled (all gates off: each phase is
// clamped by the body diode its current flows through, a phase whose current has decayed to zero is open,
// and conduction restarts only where the line-line back-EMF exceeds the bus plus two diode drops). The bus
// current it reports is what the supply delivers (negative when the diodes rectify into the bus). It models
// only the average over each period, never the switching ripple inside it, and never owns the motor.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "focrt/motor/frames.hpp"
#include "focrt/motor/pmsm.hpp"

namespace focrt::motor {

enum class GateState : std::uint8_t { kEnabled, kDisabled, kBrake };

template <typename T = double>
struct InverterParams {
  T dead_time_s{T(0)};
  T diode_forward_V{T(0.7)};
};

// Period averages of one inverter step.
template <typename T = double>
struct InverterOutputs {
  Abc<T> pole_V{};   // leg output to the negative rail
  Abc<T> phase_V{};  // phase to floating star point
  AlphaBeta<T> phase_alpha_beta_V{};
  T bus_current_A{};                 // from the supply into the inverter
  T electrical_power_W{};            // into the motor terminals, sum v_xn * i_x
  std::array<bool, 3> phase_open{};  // undriven phases with zero current at the end of the period
};

template <typename T = double>
class Inverter {
 public:
  using LegMask = std::array<bool, 3>;

  explicit Inverter(const InverterParams<T>& params = {}) : p_(params) {}

  const InverterParams<T>& params() const { return p_; }
  // Which undriven phases are open (current exactly zero, both diodes blocking).
  const std::array<bool, 3>& phase_open() const { return open_; }

  // Runs one PWM period of period_s on the motor in `substeps` RK4 steps. With kEnabled, a leg whose
  // leg_enabled entry is false has both its switches off (six-step's floating phase): it behaves like a
  // kDisabled leg while the other two switch.
  InverterOutputs<T> step(Pmsm<T>& motor, const Abc<T>& duties, GateState gates, T vbus_V, T load_torque_Nm,
                          T period_s, int substeps, LegMask leg_enabled = {true, true, true}) {
    const int n = substeps < 1 ? 1 : substeps;
    const T h = period_s / static_cast<T>(n);
    LegMask driven{true, true, true};
    Abc<T> duty_eff{};
    if (gates == GateState::kEnabled) {
      driven = leg_enabled;
      const Abc<T> i0 = motor.current_abc();
      for (int x = 0; x < 3; ++x) {
        frames::at(duty_eff, x) = effective_duty(frames::at(duties, x), frames::at(i0, x), period_s);
      }
    } else if (gates == GateState::kDisabled) {
      driven = {false, false, false};
    }
    InverterOutputs<T> out{};
    if (driven[0] && driven[1] && driven[2]) {
      open_ = {false, false, false};
      undriven_ = {false, false, false};
      const Abc<T> pole{duty_eff.a * vbus_V, duty_eff.b * vbus_V, duty_eff.c * vbus_V};
      const AlphaBeta<T> v = frames::to_alpha_beta(pole);
      T bus_charge = T(0);
      T energy = T(0);
      for (int k = 0; k < n; ++k) {
        const Abc<T> ia = motor.current_abc();
        const T pa = motor.power_in_W(v);
        motor.substep([&v](const PmsmState<T>&) { return v; }, load_torque_Nm, h);
        const Abc<T> ib = motor.current_abc();
        energy += T(0.5) * h * (pa + motor.power_in_W(v));
        bus_charge += T(0.5) * h *
                      (duty_eff.a * (ia.a + ib.a) + duty_eff.b * (ia.b + ib.b) + duty_eff.c * (ia.c + ib.c));
      }
      motor.update_thermal();
      out.pole_V = pole;
      const T mean = (pole.a + pole.b + pole.c) / T(3);
      out.phase_V = {pole.a - mean, pole.b - mean, pole.c - mean};
      out.phase_alpha_beta_V = v;
      out.bus_current_A = bus_charge / period_s;
      out.electrical_power_W = energy / period_s;
      return out;
    }
    return step_floating(motor, duty_eff, driven, vbus_V, load_torque_Nm, period_s, h, n);
  }

 private:
  enum class Rail : std::uint8_t { kDriven, kLow, kHigh, kOpen };

  T effective_duty(T duty, T current_A, T period_s) const {
    T d = std::clamp(duty, T(0), T(1));
    // During the dead time both switches are off and the current's own diode sets the pole: it pulls the
    // leg low for a current flowing into the motor and high for one flowing out. A leg that does not
    // switch in the period (d = 0 or 1) has no dead time.
    if (p_.dead_time_s > T(0) && d > T(0) && d < T(1) && period_s > T(0)) {
      const T err = p_.dead_time_s / period_s;
      if (current_A > T(0)) d -= err;
      if (current_A < T(0)) d += err;
      d = std::clamp(d, T(0), T(1));
    }
    return d;
  }

  static T phase_angle(int pole_pairs, const PmsmState<T>& x, int phase) {
    return static_cast<T>(pole_pairs) * x.theta_mech_rad -
           T(phase == 0 ? 0 : (phase == 1 ? 1 : -1)) * frames::kTwoPiOver3<T>;
  }

  static T phase_current(const PmsmState<T>& x, int pole_pairs, int phase) {
    const T theta = phase_angle(pole_pairs, x, phase);
    return x.id_A * std::cos(theta) - x.iq_A * std::sin(theta);
  }

  // d i_x / dt for a state and a stationary voltage (chain rule through the rotating frame).
  static T phase_current_rate(const Pmsm<T>& m, const PmsmState<T>& x, const AlphaBeta<T>& v, int phase) {
    const Dq<T> di = m.current_derivative(x, v);
    const int pp = m.params().pole_pairs;
    const T theta = phase_angle(pp, x, phase);
    const T w = static_cast<T>(pp) * x.omega_mech_rad_s;
    const T c = std::cos(theta);
    const T s = std::sin(theta);
    return di.d * c - di.q * s - w * (x.id_A * s + x.iq_A * c);
  }

  // Pole voltage of the open phase z that keeps d i_z / dt = 0 with the other two poles given (the rate is
  // affine in v_z0, so two evaluations solve it exactly).
  static T hold_pole_voltage(const Pmsm<T>& m, const PmsmState<T>& x, Abc<T> pole, int z) {
    frames::at(pole, z) = T(0);
    const T r0 = phase_current_rate(m, x, frames::to_alpha_beta(pole), z);
    frames::at(pole, z) = T(1);
    const T r1 = phase_current_rate(m, x, frames::to_alpha_beta(pole), z);
    return -r0 / (r1 - r0);
  }

  static Abc<T> open_circuit_emf(const Pmsm<T>& m, const PmsmState<T>& x) {
    const int pp = m.params().pole_pairs;
    const Dq<T> e{T(0), static_cast<T>(pp) * x.omega_mech_rad_s * m.params().flux_linkage_Wb};
    return frames::to_abc(frames::to_alpha_beta(e, static_cast<T>(pp) * x.theta_mech_rad));
  }

  static void zero_currents(Pmsm<T>& m) {
    PmsmState<T> s = m.state();
    s.id_A = T(0);
    s.iq_A = T(0);
    m.set_state(s);
  }

  // Sets phase z's current to zero keeping the star-point sum zero (the other two share the change).
  static void zero_phase(Pmsm<T>& m, int z) {
    PmsmState<T> s = m.state();
    const int pp = m.params().pole_pairs;
    Abc<T> i{phase_current(s, pp, 0), phase_current(s, pp, 1), phase_current(s, pp, 2)};
    const T iz = frames::at(i, z);
    for (int x = 0; x < 3; ++x) frames::at(i, x) = x == z ? T(0) : frames::at(i, x) + T(0.5) * iz;
    const Dq<T> dq = frames::to_dq(frames::to_alpha_beta(i), static_cast<T>(pp) * s.theta_mech_rad);
    s.id_A = dq.d;
    s.iq_A = dq.q;
    m.set_state(s);
  }

  int count_open() const {
    int n = 0;
    for (std::size_t x = 0; x < 3; ++x) n += (undriven_[x] && open_[x]) ? 1 : 0;
    return n;
  }

  // Opens phase z (its diode stopped conducting); two open phases force the third current to zero too.
  void open_phase(Pmsm<T>& m, int z) {
    open_[static_cast<std::size_t>(z)] = true;
    if (count_open() >= 2) {
      zero_currents(m);
    } else {
      zero_phase(m, z);
    }
  }

  // At least one leg undriven: driven legs hold duty * Vbus; an undriven leg is clamped to a rail by the
  // body diode its current flows through, or open (zero current) when both diodes block.
  InverterOutputs<T> step_floating(Pmsm<T>& motor, const Abc<T>& duty_eff, LegMask driven, T vbus_V,
                                   T load_torque_Nm, T period_s, T h, int n) {
    const T v_lo = -p_.diode_forward_V;
    const T v_hi = vbus_V + p_.diode_forward_V;
    {
      // A leg that has just been turned off carries its current on into a diode unless that is zero.
      const Abc<T> i = motor.current_abc();
      for (std::size_t x = 0; x < 3; ++x) {
        if (driven[x]) {
          open_[x] = false;
        } else if (!undriven_[x]) {
          open_[x] = frames::at(i, static_cast<int>(x)) == T(0);
        }
        undriven_[x] = !driven[x];
      }
      if (count_open() >= 2) zero_currents(motor);
    }
    Abc<T> pole_sum{};
    AlphaBeta<T> v_sum{};
    T bus_charge = T(0);
    T energy = T(0);
    for (int k = 0; k < n; ++k) {
      T remaining = h;
      for (int event = 0; event < 4 && remaining > T(0); ++event) {
        // Topology for this (part of the) step, from the state at its start.
        std::array<Rail, 3> rail{};
        const PmsmState<T> s0 = motor.state();
        const Abc<T> i0 = motor.current_abc();
        int driven_leg = -1;
        for (int x = 0; x < 3; ++x) {
          const auto ux = static_cast<std::size_t>(x);
          if (driven[ux]) {
            rail[ux] = Rail::kDriven;
            driven_leg = x;
          } else if (open_[ux]) {
            rail[ux] = Rail::kOpen;
          } else {
            rail[ux] = frames::at(i0, x) > T(0) ? Rail::kLow : Rail::kHigh;
          }
        }
        auto n_open_now = [&rail]() {
          int c = 0;
          for (Rail r : rail) c += r == Rail::kOpen ? 1 : 0;
          return c;
        };
        if (n_open_now() >= 2) {
          // No current flows, so each terminal sits at its back-EMF plus a common offset, fixed by a driven
          // leg if there is one. A diode starts to conduct where that puts the terminal beyond its rail;
          // with no driven leg the offset floats and conduction needs a line back-EMF above the rails' span.
          const Abc<T> e = open_circuit_emf(motor, s0);
          if (driven_leg >= 0) {
            const T offset = frames::at(duty_eff, driven_leg) * vbus_V - frames::at(e, driven_leg);
            for (int x = 0; x < 3; ++x) {
              const auto ux = static_cast<std::size_t>(x);
              if (rail[ux] != Rail::kOpen) continue;
              const T v = frames::at(e, x) + offset;
              if (v > v_hi) rail[ux] = Rail::kHigh;
              if (v < v_lo) rail[ux] = Rail::kLow;
            }
          } else {
            int hi = 0;
            int lo = 0;
            for (int x = 1; x < 3; ++x) {
              if (frames::at(e, x) > frames::at(e, hi)) hi = x;
              if (frames::at(e, x) < frames::at(e, lo)) lo = x;
            }
            if (frames::at(e, hi) - frames::at(e, lo) > v_hi - v_lo) {
              rail[static_cast<std::size_t>(hi)] = Rail::kHigh;
              rail[static_cast<std::size_t>(lo)] = Rail::kLow;
            }
          }
        }
        int z = -1;
        if (n_open_now() == 1) {
          for (int x = 0; x < 3; ++x) {
            if (rail[static_cast<std::size_t>(x)] == Rail::kOpen) z = x;
          }
        }
        auto pole_of = [&](const PmsmState<T>& x) {
          Abc<T> pole{};
          for (int ph = 0; ph < 3; ++ph) {
            const Rail r = rail[static_cast<std::size_t>(ph)];
            T v = T(0);
            if (r == Rail::kDriven) v = frames::at(duty_eff, ph) * vbus_V;
            if (r == Rail::kLow) v = v_lo;
            if (r == Rail::kHigh) v = v_hi;
            frames::at(pole, ph) = v;
          }
          const int open_count = n_open_now();
          if (open_count >= 2) {
            const Abc<T> e = open_circuit_emf(motor, x);
            const T offset = driven_leg >= 0
                                 ? frames::at(duty_eff, driven_leg) * vbus_V - frames::at(e, driven_leg)
                                 : T(0.5) * vbus_V;
            for (int ph = 0; ph < 3; ++ph) {
              if (rail[static_cast<std::size_t>(ph)] == Rail::kOpen)
                frames::at(pole, ph) = frames::at(e, ph) + offset;
            }
          } else if (z >= 0) {
            frames::at(pole, z) = hold_pole_voltage(motor, x, pole, z);
          }
          return pole;
        };
        if (z >= 0) {
          const T vz = frames::at(pole_of(s0), z);
          if (vz > v_hi || vz < v_lo) {
            // The open phase's own diode starts to conduct.
            rail[static_cast<std::size_t>(z)] = vz > v_hi ? Rail::kHigh : Rail::kLow;
            z = -1;
          }
        }
        for (std::size_t x = 0; x < 3; ++x) {
          if (rail[x] == Rail::kLow || rail[x] == Rail::kHigh) open_[x] = false;
        }
        auto voltage = [&](const PmsmState<T>& x) { return frames::to_alpha_beta(pole_of(x)); };

        const Pmsm<T> saved = motor;
        T dt = remaining;
        motor.substep(voltage, load_torque_Nm, dt);
        // A diode whose current reversed has turned off inside the step: redo the step up to the (linearly
        // interpolated) zero crossing and open the phase there.
        const Abc<T> i1 = motor.current_abc();
        int first = -1;
        T frac = T(1);
        for (int x = 0; x < 3; ++x) {
          const Rail r = rail[static_cast<std::size_t>(x)];
          if (r != Rail::kLow && r != Rail::kHigh) continue;
          const T a = frames::at(i0, x);
          const T b = frames::at(i1, x);
          const bool reversed = r == Rail::kLow ? b < T(0) : b > T(0);
          if (!reversed) continue;
          const T f = (a != b) ? std::clamp(a / (a - b), T(0), T(1)) : T(0);
          if (first < 0 || f < frac) {
            frac = f;
            first = x;
          }
        }
        if (first >= 0) {
          motor = saved;
          dt = remaining * frac;
          if (dt > T(0)) motor.substep(voltage, load_torque_Nm, dt);
        }
        // Period averages by the trapezoid rule on the sub-interval.
        const Abc<T> pole_a = pole_of(s0);
        const Abc<T> pole_b = pole_of(motor.state());
        const AlphaBeta<T> va = frames::to_alpha_beta(pole_a);
        const AlphaBeta<T> vb = frames::to_alpha_beta(pole_b);
        const Abc<T> ib = motor.current_abc();
        const AlphaBeta<T> ia_ab = frames::to_alpha_beta(i0);
        const AlphaBeta<T> ib_ab = frames::to_alpha_beta(ib);
        const T half = T(0.5) * dt;
        pole_sum.a += half * (pole_a.a + pole_b.a);
        pole_sum.b += half * (pole_a.b + pole_b.b);
        pole_sum.c += half * (pole_a.c + pole_b.c);
        v_sum.alpha += half * (va.alpha + vb.alpha);
        v_sum.beta += half * (va.beta + vb.beta);
        energy +=
            half * T(1.5) *
            (va.alpha * ia_ab.alpha + va.beta * ia_ab.beta + vb.alpha * ib_ab.alpha + vb.beta * ib_ab.beta);
        for (int x = 0; x < 3; ++x) {
          const Rail r = rail[static_cast<std::size_t>(x)];
          // Supply current: a driven leg draws duty * i, a high-side diode passes its (negative) current.
          const T share = r == Rail::kDriven ? frames::at(duty_eff, x) : (r == Rail::kHigh ? T(1) : T(0));
          bus_charge += half * share * (frames::at(i0, x) + frames::at(ib, x));
        }
        if (first >= 0) open_phase(motor, first);
        // An open phase drifts off zero only by the integrator's truncation error; put it back exactly.
        if (z >= 0 && first != z) {
          open_[static_cast<std::size_t>(z)] = true;
          if (count_open() >= 2) {
            zero_currents(motor);
          } else {
            zero_phase(motor, z);
          }
        }
        if (n_open_now() >= 2) zero_currents(motor);
        remaining -= dt;
      }
    }
    motor.update_thermal();
    InverterOutputs<T> out{};
    out.pole_V = {pole_sum.a / period_s, pole_sum.b / period_s, pole_sum.c / period_s};
    const T mean = (out.pole_V.a + out.pole_V.b + out.pole_V.c) / T(3);
    out.phase_V = {out.pole_V.a - mean, out.pole_V.b - mean, out.pole_V.c - mean};
    out.phase_alpha_beta_V = {v_sum.alpha / period_s, v_sum.beta / period_s};
    out.bus_current_A = bus_charge / period_s;
    out.electrical_power_W = energy / period_s;
    for (std::size_t x = 0; x < 3; ++x) out.phase_open[x] = undriven_[x] && open_[x];
    return out;
  }

  InverterParams<T> p_;
  std::array<bool, 3> open_{};
  std::array<bool, 3> undriven_{};
};

}  // namespace focrt::motor
