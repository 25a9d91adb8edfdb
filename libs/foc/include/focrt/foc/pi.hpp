// Discrete PI controllers for the ISR: the seed's velocity (incremental) form, and a positional form with
// an explicit integrator that supports anti-windup by conditional integration and by back-calculation.
// No allocation, no state beyond a few scalars. A controller must never output a value outside its
// current limits, and must never integrate NaN silently (a NaN error leaves the integrator untouched and
// yields the clamped feed-forward).
//
// Integration is backward Euler: I[n] = I[n-1] + Ki*Ts*e[n], u[n] = Kp*e[n] + I[n] + ff. Unrolled, this is
// exactly the seed's recurrence u[n] = u[n-1] + Kp*(e[n]-e[n-1]) + Ki*Ts*e[n] (with u[-1] = e[-1] = 0).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace focrt::foc {

enum class AntiWindup {
  kNone,         // integrate always (windup demonstrable; for comparison only)
  kConditional,  // freeze the integrator while the output is at a limit and the error pushes further into it
  kBackCalculation,  // I += Ki*Ts*e + Kaw*Ts*(u_clamped - u_unclamped)
};

template <typename T>
struct PiConfig {
  T kp{};    // output units per error unit
  T ki{};    // output units per (error unit * s): u = kp*e + ki*integral(e dt)
  T ts_s{};  // sample period
  T out_min{-std::numeric_limits<T>::infinity()};
  T out_max{std::numeric_limits<T>::infinity()};
  AntiWindup anti_windup = AntiWindup::kBackCalculation;
  // Back-calculation tracking gain [1/s] (1/Tt in Astrom's notation). Kaw*Ts = 1 resets the integrator so
  // that the output sits exactly on the limit; a common choice is ki/kp (Tt = Ti). See default_kaw().
  T kaw_1_s{};
};

// The tracking gain Tt = Ti = kp/ki, i.e. Kaw = ki/kp; zero when kp is zero.
template <typename T>
[[nodiscard]] inline T default_kaw(T kp, T ki) {
  return kp != T(0) ? ki / kp : T(0);
}

// Positional PI with explicit integrator and anti-windup. Output limits may be changed every step
// (the current loop moves the q limit with Vd).
template <typename T>
class Pi {
 public:
  Pi() = default;
  explicit Pi(const PiConfig<T>& config) { configure(config); }

  void configure(const PiConfig<T>& config) {
    config_ = config;
    ki_ts_ = config.ki * config.ts_s;
    kaw_ts_ = config.kaw_1_s * config.ts_s;
  }
  [[nodiscard]] const PiConfig<T>& config() const { return config_; }

  void set_output_limits(T out_min, T out_max) {
    config_.out_min = out_min;
    config_.out_max = out_max;
  }

  // RT: one sample with no feed-forward.
  T isr_update(T error) { return isr_update(error, T(0)); }

  // RT: one sample. feed_forward is added before the clamp (so it counts towards saturation).
  T isr_update(T error, T feed_forward) {
    const T lo = config_.out_min;
    const T hi = config_.out_max;
    // A corrupt feed-forward (e.g. NaN speed) must not reach the output or the integrator.
    if (!std::isfinite(feed_forward)) feed_forward = T(0);
    if (!std::isfinite(error)) {
      last_unclamped_ = feed_forward;
      last_output_ = clamp_to(feed_forward, lo, hi);
      saturated_ = last_output_ != last_unclamped_;
      return last_output_;
    }
    const T p_term = config_.kp * error;
    T integrator = integrator_ + ki_ts_ * error;
    if (config_.anti_windup == AntiWindup::kConditional) {
      // Judged on the output before this step's integration, so the output can still reach the limit;
      // integrating is always allowed when it moves the output back into range.
      const T before = p_term + integrator_ + feed_forward;
      if ((before >= hi && error > T(0)) || (before <= lo && error < T(0))) integrator = integrator_;
    }
    const T unclamped = p_term + integrator + feed_forward;
    const T output = clamp_to(unclamped, lo, hi);
    if (config_.anti_windup == AntiWindup::kBackCalculation) {
      integrator += kaw_ts_ * (output - unclamped);
    }
    integrator_ = integrator;
    last_unclamped_ = unclamped;
    last_output_ = output;
    saturated_ = output != unclamped;
    return output;
  }

  // RT: one back-calculation sample with this step's symmetric limit, output in [-limit, limit], for a
  // caller that has already checked that the error and the feed-forward are finite and limit >= 0: the
  // arithmetic of isr_update() with AntiWindup::kBackCalculation, without its guards and mode switch (the
  // current loop's common path). Inside the limit (one test) the back-calculation term is 0 and the
  // integrator is the sum itself. It updates the integrator and sets `saturated` (output != unclamped)
  // only: saturated(), output() and unclamped_output() stay those of the last isr_update(), and the stored
  // limits are left as they are.
  T isr_update_back_calculation(T error, T feed_forward, T limit, bool& saturated) {
    const T p_term = config_.kp * error;
    const T integrator = integrator_ + ki_ts_ * error;
    const T unclamped = p_term + integrator + feed_forward;
    if (std::fabs(unclamped) <= limit) {
      integrator_ = integrator;
      saturated = false;
      return unclamped;
    }
    const T output = unclamped < -limit ? -limit : (limit < unclamped ? limit : unclamped);
    integrator_ = integrator + kaw_ts_ * (output - unclamped);
    saturated = output != unclamped;
    return output;
  }

  // RT: one sample with the limits for this step.
  T isr_update(T error, T feed_forward, T out_min, T out_max) {
    set_output_limits(out_min, out_max);
    return isr_update(error, feed_forward);
  }

  void reset(T integrator = T(0)) {
    integrator_ = integrator;
    last_output_ = T(0);
    last_unclamped_ = T(0);
    saturated_ = false;
  }

  [[nodiscard]] T integrator() const { return integrator_; }
  [[nodiscard]] bool saturated() const { return saturated_; }
  [[nodiscard]] T output() const { return last_output_; }
  [[nodiscard]] T unclamped_output() const { return last_unclamped_; }

 private:
  // min/max rather than std::clamp: inverted limits (lo > hi) must give a defined result (hi), not UB.
  static T clamp_to(T x, T lo, T hi) { return std::min(std::max(x, lo), hi); }

  PiConfig<T> config_{};
  T ki_ts_{};   // ki * ts, per sample
  T kaw_ts_{};  // kaw * ts, per sample
  T integrator_{};
  T last_output_{};
  T last_unclamped_{};
  bool saturated_ = false;
};

// The seed's velocity form u[n] = u[n-1] + Kp*(e[n]-e[n-1]) + Ki*Ts*e[n], output clamped. When
// clamp_state is true the stored u[n-1] is the clamped output, which is the incremental form's built-in
// anti-windup; when false the stored value is unclamped and it winds up like a bare integrator.
template <typename T>
class PiVelocity {
 public:
  PiVelocity() = default;
  explicit PiVelocity(const PiConfig<T>& config, bool clamp_state = true)
      : config_(config), clamp_state_(clamp_state) {}

  // RT: one sample.
  T isr_update(T error) {
    if (!std::isfinite(error)) return std::min(std::max(u_prev_, config_.out_min), config_.out_max);
    const T u = u_prev_ + config_.kp * (error - e_prev_) + config_.ki * config_.ts_s * error;
    const T output = std::min(std::max(u, config_.out_min), config_.out_max);
    saturated_ = output != u;
    u_prev_ = clamp_state_ ? output : u;
    e_prev_ = error;
    return output;
  }

  void reset() {
    u_prev_ = T(0);
    e_prev_ = T(0);
    saturated_ = false;
  }
  [[nodiscard]] bool saturated() const { return saturated_; }

 private:
  PiConfig<T> config_{};
  bool clamp_state_ = true;
  T u_prev_{};
  T e_prev_{};
  bool saturated_ = false;
};

}  // namespace focrt::foc
