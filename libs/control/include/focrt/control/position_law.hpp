// Position / impedance law of moteus' position mode and the seed's set_position():
//   torque = kp·kp_scale·(pos_cmd − pos) + kd·kd_scale·(vel_cmd − vel) + ff + ki·∫(pos_cmd − pos),
// the integral bounded by ±ilimit, the sum clamped to ±maximum torque. Positions in output revolutions,
// gains in N·m/rev and N·m/(rev/s). Runs in the ISR; it never returns a torque outside ±max_torque_Nm.
#pragma once

#include <cmath>

#include <limits>
#include "focrt/control/scalar.hpp"

namespace focrt::control {

template <typename T>
struct PositionGains {
  T kp_Nm_rev = T(0);
  T ki_Nm_rev_s = T(0);
  T kd_Nm_s_rev = T(0);
  T ilimit_Nm = T(0);  // bound on the integral term's torque
};

template <typename T>
struct PositionInput {
  T position_cmd_rev = T(0);
  T velocity_cmd_rev_s = T(0);
  T feedforward_Nm = T(0);
  T kp_scale = T(1);
  T kd_scale = T(1);
  T max_torque_Nm = std::numeric_limits<T>::infinity();
  T position_rev = T(0);    // measured
  T velocity_rev_s = T(0);  // measured
};

template <typename T>
struct PositionOutput {
  T torque_Nm = T(0);
  T p_term_Nm = T(0);
  T d_term_Nm = T(0);
  T i_term_Nm = T(0);
  bool limited = false;  // the clamp to ±max torque was active
};

template <typename T>
class PositionLaw {
 public:
  void reset() { integral_Nm_ = T(0); }
  T integral_Nm() const { return integral_Nm_; }

  // The gains with a command's scales applied (kp·kp_scale, kd·kd_scale), for isr_update_scaled().
  static PositionGains<T> scaled(const PositionGains<T>& g, T kp_scale, T kd_scale) {
    PositionGains<T> s = g;
    s.kp_Nm_rev = g.kp_Nm_rev * kp_scale;
    s.kd_Nm_s_rev = g.kd_Nm_s_rev * kd_scale;
    return s;
  }

  // RT: one step of dt seconds.
  PositionOutput<T> isr_update(const PositionGains<T>& g, const PositionInput<T>& in, T dt_s) {
    return isr_update_scaled(scaled(g, in.kp_scale, in.kd_scale), in, dt_s);
  }

  // RT: the same step with gains from scaled() (a caller that keeps them per command); in.kp_scale and
  // in.kd_scale are not read.
  PositionOutput<T> isr_update_scaled(const PositionGains<T>& g, const PositionInput<T>& in, T dt_s) {
    PositionOutput<T> out;
    const T pos_err = in.position_cmd_rev - in.position_rev;
    const T vel_err = in.velocity_cmd_rev_s - in.velocity_rev_s;
    out.p_term_Nm = g.kp_Nm_rev * pos_err;
    out.d_term_Nm = g.kd_Nm_s_rev * vel_err;
    if (g.ki_Nm_rev_s != T(0)) {
      integral_Nm_ += g.ki_Nm_rev_s * pos_err * dt_s;
      integral_Nm_ = max_of(-g.ilimit_Nm, min_of(g.ilimit_Nm, integral_Nm_));
    } else {
      integral_Nm_ = T(0);
    }
    out.i_term_Nm = integral_Nm_;
    const T raw = out.p_term_Nm + out.d_term_Nm + out.i_term_Nm + in.feedforward_Nm;
    const T lim = std::fabs(in.max_torque_Nm);
    out.torque_Nm = raw;
    if (std::fabs(raw) <= lim) return out;  // the common case: inside the bound, one test
    out.torque_Nm = max_of(-lim, min_of(lim, raw));
    out.limited = out.torque_Nm != raw;
    if (std::isnan(raw)) {
      out.torque_Nm = T(0);
      out.limited = true;
    }
    return out;
  }

 private:
  T integral_Nm_ = T(0);
};

}  // namespace focrt::control
