// Trajectory limiter: turns a (position, velocity) command into a setpoint that moves toward it with
// |velocity| <= v_max and |acceleration| <= a_max, arriving at the target with the commanded velocity
// (the target itself moves at that velocity), as moteus' position mode does. With a NaN target position
// it only ramps the velocity (velocity mode). Runs in the ISR: O(1), no allocation, no double.
// It must never produce a step in setpoint velocity larger than a_max·dt while limits are finite.
#pragma once

#include <cmath>

#include <limits>
#include "focrt/control/scalar.hpp"

namespace focrt::control {

template <typename T>
struct TrajectoryLimits {
  T max_velocity_rev_s = std::numeric_limits<T>::infinity();
  T max_acceleration_rev_s2 = std::numeric_limits<T>::infinity();
};

template <typename T>
struct TrajectorySetpoint {
  T position_rev = T(0);
  T velocity_rev_s = T(0);
  T acceleration_rev_s2 = T(0);
  bool complete = true;  // the setpoint has reached the (moving) target
};

template <typename T>
class TrajectoryLimiter {
 public:
  // Start from the measured state (entering position mode from another mode).
  void reset(T position_rev, T velocity_rev_s) {
    sp_ = TrajectorySetpoint<T>{position_rev, velocity_rev_s, T(0), false};
    pos_.set(position_rev);
  }

  const TrajectorySetpoint<T>& setpoint() const { return sp_; }

  // RT: one step of dt seconds. target_position_rev may be NaN (velocity only).
  const TrajectorySetpoint<T>& isr_update(T target_position_rev, T target_velocity_rev_s,
                                          const TrajectoryLimits<T>& lim, T dt_s) {
    if (!(lim.max_acceleration_rev_s2 == c_.a_max && lim.max_velocity_rev_s == c_.v_max && dt_s == c_.dt)) {
      set_limits(lim, dt_s);
    }
    return isr_update(target_position_rev, target_velocity_rev_s);
  }

  // Limits and period for the two-argument isr_update(); call when they change (a new command), not
  // every period.
  void set_limits(const TrajectoryLimits<T>& lim, T dt_s) {
    c_.a_max = lim.max_acceleration_rev_s2;
    c_.v_max = lim.max_velocity_rev_s;
    c_.dt = dt_s;
    c_.a_step = c_.a_max * dt_s;
    c_.capture = capture_distance(c_.a_max, c_.v_max, dt_s);
    c_.inv_dt = T(1) / dt_s;
    c_.a_finite = std::isfinite(c_.a_max);
    c_.unlimited = !c_.a_finite && !std::isfinite(c_.v_max);
    // With these limits a setpoint at rest on a target at rest stays locked on (the lock test below holds
    // for zero error and zero relative velocity; NaN or negative limits never lock).
    c_.rest_locks = !c_.unlimited && c_.v_max >= T(0) && c_.a_step >= T(0) && !std::isnan(c_.capture) &&
                    std::isfinite(c_.inv_dt);
  }

  // RT: one step with the limits last given to set_limits().
  const TrajectorySetpoint<T>& isr_update(T target_position_rev, T target_velocity_rev_s) {
    // At rest on a target at rest (a zero difference also rules out an infinite target): the locked-on
    // step below would give exactly this, so its tests are skipped.
    if (target_position_rev - sp_.position_rev == T(0) && target_velocity_rev_s == T(0) &&
        sp_.velocity_rev_s == T(0) && c_.rest_locks) {
      sp_.position_rev = target_position_rev;
      pos_.set(target_position_rev);
      sp_.velocity_rev_s = target_velocity_rev_s;
      sp_.acceleration_rev_s2 = T(0);
      sp_.complete = true;
      return sp_;
    }
    const T dt_s = c_.dt;
    const T a_max = c_.a_max;
    const T v_max = c_.v_max;
    const T v_target = std::fabs(target_velocity_rev_s) <= v_max
                           ? target_velocity_rev_s
                           : max_of(-v_max, min_of(v_max, target_velocity_rev_s));
    const T v_prev = sp_.velocity_rev_s;

    if (std::isnan(target_position_rev)) {
      // Velocity mode: ramp velocity, integrate position.
      const T dv = limit_step(v_target - v_prev, c_.a_step);
      const T v_new = v_prev + dv;
      pos_.add(T(0.5) * (v_prev + v_new) * dt_s);
      sp_.position_rev = pos_.sum;
      sp_.velocity_rev_s = v_new;
      sp_.acceleration_rev_s2 = dv * c_.inv_dt;
      sp_.complete = (v_new == v_target);
      return sp_;
    }

    if (c_.unlimited) {
      sp_.position_rev = target_position_rev;
      pos_.set(target_position_rev);
      sp_.velocity_rev_s = target_velocity_rev_s;
      sp_.acceleration_rev_s2 = T(0);
      sp_.complete = true;
      return sp_;
    }

    // Work relative to the target, which moves at v_target: e = target - setpoint.
    const T e = target_position_rev - sp_.position_rev;
    const T ev = v_target - v_prev;  // relative velocity of target w.r.t. setpoint
    const T a_step = c_.a_step;
    // Locked on when following the target for this step stays inside the limits (the target advanced by
    // v_target·dt since the last step when the setpoint was on it).
    // The relative-velocity test first: while moving it fails, and the capture distance is not needed.
    if (std::fabs(ev) <= a_step &&
        std::fabs(e - v_target * dt_s) <= max_of(c_.capture, T(16) * std::numeric_limits<T>::epsilon() *
                                                                 (T(1) + std::fabs(target_position_rev)))) {
      // Locked on: follow the target exactly.
      sp_.acceleration_rev_s2 = (v_target - v_prev) * c_.inv_dt;
      sp_.position_rev = target_position_rev;
      pos_.set(target_position_rev);
      sp_.velocity_rev_s = v_target;
      sp_.complete = true;
      return sp_;
    }
    // Desired relative velocity: the fastest approach from which braking at a_max still ends on the target
    // with its velocity, less half a step so the discrete braking does not overshoot. e_rel is the error
    // left after this step if the setpoint moved with the target.
    const T e_rel = e - v_target * dt_s;
    T v_rel_des = std::fabs(e_rel) * c_.inv_dt;
    if (c_.a_finite) {
      const T s = max_of(T(0), std::fabs(e_rel) - T(0.5) * std::fabs(ev) * dt_s);
      v_rel_des = min_of(v_rel_des, std::sqrt(T(2) * a_max * s));
    }
    v_rel_des = std::copysign(v_rel_des, e_rel);
    // Absolute desired velocity, within the velocity limit.
    T v_des = v_target + v_rel_des;
    v_des = max_of(-v_max, min_of(v_max, v_des));
    const T dv = limit_step(v_des - v_prev, a_step);
    const T v_new = v_prev + dv;
    pos_.add(T(0.5) * (v_prev + v_new) * dt_s);
    sp_.position_rev = pos_.sum;
    sp_.velocity_rev_s = v_new;
    sp_.acceleration_rev_s2 = dv * c_.inv_dt;
    sp_.complete = false;
    return sp_;
  }

 private:
  static T limit_step(T x, T lim) { return max_of(-lim, min_of(lim, x)); }
  static T capture_distance(T a_max, T v_max, T dt_s) {
    // Within this distance the remaining motion fits in one step at the limits.
    T d = std::isfinite(a_max) ? a_max * dt_s * dt_s : std::numeric_limits<T>::infinity();
    if (std::isfinite(v_max)) d = min_of(d, v_max * dt_s);
    return d;
  }

  // Values that depend only on the limits and the period, recomputed when those change.
  struct Cache {
    T a_max = std::numeric_limits<T>::quiet_NaN();  // NaN never compares equal: the first call refreshes
    T v_max = std::numeric_limits<T>::quiet_NaN();
    T dt = T(0);
    T a_step = T(0);
    T capture = T(0);
    T inv_dt = T(0);
    bool a_finite = false;
    bool unlimited = false;
    bool rest_locks = false;
  };

  TrajectorySetpoint<T> sp_{};
  CompensatedSum<T> pos_{};  // the setpoint position, integrated without losing small increments
  Cache c_{};
};

}  // namespace focrt::control
