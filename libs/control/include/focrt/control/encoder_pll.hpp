// Encoder tracking observer (type-II PLL): from raw encoder counts it estimates the unwrapped position
// (whole turns kept as an integer so float keeps its resolution) and the velocity, with a critically damped
// loop of the configured bandwidth: kp = 2ω, ki = ω². It also returns the innovation (measured − predicted
// angle) so the caller can detect a jump no real motion could make. RT-safe, no allocation; it never
// touches the hardware and knows nothing of faults.
#pragma once

#include <cmath>

#include <cstdint>
#include <numbers>
#include "focrt/control/scalar.hpp"

namespace focrt::control {

template <typename T>
class EncoderPll {
 public:
  // counts_per_rev > 0; bandwidth_Hz > 0; dt_s the update period.
  void configure(uint32_t counts_per_rev, T bandwidth_Hz, T dt_s) {
    cpr_ = counts_per_rev;
    inv_cpr_ = T(1) / T(counts_per_rev);
    const T w = T(2) * std::numbers::pi_v<T> * bandwidth_Hz;
    kp_dt_ = T(2) * w * dt_s;
    ki_dt_ = w * w * dt_s;
    dt_s_ = dt_s;
  }

  // Start at a measured count with zero velocity (first valid sample).
  void reset(uint32_t count) {
    frac_rev_ = T(count % cpr_) * inv_cpr_;
    measured_rev_ = frac_rev_;
    turns_ = 0;
    velocity_rev_s_ = T(0);
  }

  // RT: the angle the observer expects at the next sample, in [0, 1) rev.
  T predicted_fraction_rev() const { return wrap01(frac_rev_ + velocity_rev_s_ * dt_s_); }

  // RT: one update with a new count; returns the innovation in rev, within [−0.5, 0.5).
  T isr_update(uint32_t count) {
    const T meas = T(count % cpr_) * inv_cpr_;
    measured_rev_ = meas;
    frac_rev_ += velocity_rev_s_ * dt_s_;
    const T err = wrap_half(meas - frac_rev_);
    frac_rev_ += kp_dt_ * err;
    velocity_rev_s_ += ki_dt_ * err;
    // Keep the fraction in [0, 1) and count whole turns (the loops only when it left that range).
    if (frac_rev_ < T(0) || frac_rev_ >= T(1)) [[unlikely]] {
      while (frac_rev_ >= T(1)) {
        frac_rev_ -= T(1);
        ++turns_;
      }
      while (frac_rev_ < T(0)) {
        frac_rev_ += T(1);
        --turns_;
      }
    }
    return err;
  }

  T position_rev() const { return T(turns_) + frac_rev_; }
  T fraction_rev() const { return frac_rev_; }
  int32_t turns() const { return turns_; }
  T velocity_rev_s() const { return velocity_rev_s_; }
  T counts_to_rev(uint32_t count) const { return T(count % cpr_) * inv_cpr_; }
  // The last count given to reset() / isr_update(), in [0, 1) rev (unfiltered).
  T measured_fraction_rev() const { return measured_rev_; }

  static T wrap_half(T x) { return wrap_half_small(x); }
  static T wrap01(T x) { return x - floor_small(x); }

 private:
  uint32_t cpr_ = 1;
  T inv_cpr_ = T(1);
  T kp_dt_ = T(0);
  T ki_dt_ = T(0);
  T dt_s_ = T(0);
  T frac_rev_ = T(0);
  T measured_rev_ = T(0);
  int32_t turns_ = 0;
  T velocity_rev_s_ = T(0);
};

}  // namespace focrt::control
