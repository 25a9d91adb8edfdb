// Peak-current budget (I²t): the current limit may rise from the continuous rating to the peak rating
// for a bounded time. The budget is ∫(i² − i_cont²)dt, allowed up to (i_peak² − i_cont²)·t_peak; when it is
// spent the limit falls back to the continuous rating until the current has been below it long enough to
// refill. Updated from the main loop with the measured current magnitude. It never lets the limit exceed
// the peak rating or fall below the continuous one.
#pragma once

#include <cmath>

namespace focrt::control {

template <typename T>
struct PeakCurrentConfig {
  T continuous_A = T(10);
  T peak_A = T(15);
  T peak_time_s = T(5);  // how long the peak may be held starting from a full budget
};

template <typename T>
class PeakCurrentLimiter {
 public:
  // RT-safe. Returns the current limit to apply from now on.
  T update(const PeakCurrentConfig<T>& c, T current_magnitude_A, T dt_s) {
    const T cont2 = c.continuous_A * c.continuous_A;
    const T capacity = (c.peak_A * c.peak_A - cont2) * c.peak_time_s;
    used_A2s_ += (current_magnitude_A * current_magnitude_A - cont2) * dt_s;
    used_A2s_ = std::fmax(T(0), std::fmin(capacity, used_A2s_));
    // Taper the limit over the last 10 % of the budget so it does not step.
    const T remaining = capacity > T(0) ? T(1) - used_A2s_ / capacity : T(0);
    const T frac = std::fmin(T(1), remaining * T(10));
    limit_A_ = c.continuous_A + (c.peak_A - c.continuous_A) * frac;
    return limit_A_;
  }
  T limit_A() const { return limit_A_; }
  T used_A2s() const { return used_A2s_; }
  void reset() { used_A2s_ = T(0); }

 private:
  T used_A2s_ = T(0);
  T limit_A_ = T(0);
};

}  // namespace focrt::control
