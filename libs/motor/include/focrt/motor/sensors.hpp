// Sensor models between the plant and the firmware: phase-current ADC (offset, gain error, Gaussian noise,
// N-bit quantisation over +-full scale, saturation), incremental/absolute encoder (counts per revolution,
// mounting offset, direction, fault hooks: freeze, signal loss, jump), bus-voltage ADC and winding
// temperature sensor. Noise comes from a deterministic seeded generator written here (xorshift64* plus
// Box-Muller), so every run is reproducible on every platform. Sensors only read the plant; they never
// change it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "focrt/motor/frames.hpp"
#include "focrt/motor/pmsm.hpp"

namespace focrt::motor {

// xorshift64* (Marsaglia's xorshift with a multiplicative output scramble); period 2^64 - 1.
class Xorshift64 {
 public:
  explicit constexpr Xorshift64(std::uint64_t seed) : s_(seed == 0 ? 0x9E3779B97F4A7C15ULL : seed) {}
  constexpr std::uint64_t next_u64() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 0x2545F4914F6CDD1DULL;
  }
  // Uniform in (0, 1]: never 0, so log() in Box-Muller is finite.
  template <typename T>
  T uniform() {
    return (static_cast<T>(next_u64() >> 11) + T(1)) * (T(1) / T(9007199254740992.0));
  }

 private:
  std::uint64_t s_;
};

template <typename T = double>
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : rng_(seed) {}
  // Standard normal sample (Box-Muller; the second value of each pair is kept for the next call).
  T next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const T r = std::sqrt(T(-2) * std::log(rng_.template uniform<T>()));
    const T a = T(2) * std::numbers::pi_v<T> * rng_.template uniform<T>();
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  Xorshift64 rng_;
  bool has_spare_{false};
  T spare_{};
};

// Bipolar N-bit converter over [-full_scale, +full_scale): code = round(x / lsb) + 2^(N-1), clamped.
template <typename T>
struct AdcCode {
  std::uint16_t count{};
  bool saturated{};
};

template <typename T>
AdcCode<T> quantise_bipolar(T x, T full_scale, int bits) {
  const T levels = static_cast<T>(std::uint32_t{1} << bits);
  const T lsb = T(2) * full_scale / levels;
  const T code = std::floor(x / lsb + T(0.5)) + levels * T(0.5);
  const T top = levels - T(1);
  const T c = std::clamp(code, T(0), top);
  return {static_cast<std::uint16_t>(c), code < T(0) || code > top};
}

template <typename T = double>
struct CurrentAdcParams {
  T full_scale_A{T(60)};  // reads -full_scale .. +full_scale - 1 LSB
  int bits{12};
  Abc<T> offset_A{};
  Abc<T> gain{T(1), T(1), T(1)};  // 1 = no gain error
  T noise_rms_A{T(0)};
  int phases{3};  // 2: only a and b are converted (c reads as mid-scale, not valid)
  std::uint64_t seed{0x5EED0001ULL};
};

template <typename T = double>
struct CurrentSample {
  std::array<std::uint16_t, 3> counts{};
  Abc<T> current_A{};  // counts converted with the nominal scale and mid-scale zero, as firmware would
  std::array<bool, 3> saturated{};
  int phases{3};
};

template <typename T = double>
class CurrentAdc {
 public:
  explicit CurrentAdc(const CurrentAdcParams<T>& p) : p_(p), noise_(p.seed) {}
  const CurrentAdcParams<T>& params() const { return p_; }
  T amps_per_count() const { return T(2) * p_.full_scale_A / static_cast<T>(std::uint32_t{1} << p_.bits); }
  std::uint16_t zero_count() const { return static_cast<std::uint16_t>(std::uint32_t{1} << (p_.bits - 1)); }

  CurrentSample<T> sample(const Abc<T>& true_current_A) {
    CurrentSample<T> out;
    out.phases = p_.phases;
    for (int x = 0; x < 3; ++x) {
      const auto ux = static_cast<std::size_t>(x);
      if (x >= p_.phases) {
        out.counts[ux] = zero_count();
        continue;
      }
      T v = frames::at(p_.gain, x) * frames::at(true_current_A, x) + frames::at(p_.offset_A, x);
      if (p_.noise_rms_A > T(0)) v += p_.noise_rms_A * noise_.next();
      const AdcCode<T> c = quantise_bipolar(v, p_.full_scale_A, p_.bits);
      out.counts[ux] = c.count;
      out.saturated[ux] = c.saturated;
      frames::at(out.current_A, x) =
          (static_cast<T>(c.count) - static_cast<T>(zero_count())) * amps_per_count();
    }
    return out;
  }

 private:
  CurrentAdcParams<T> p_;
  GaussianNoise<T> noise_;
};

template <typename T = double>
struct EncoderParams {
  std::uint32_t counts_per_rev{16384};
  T offset_mech_rad{T(0)};  // encoder zero relative to the rotor d axis aligned with phase a
  int direction{1};         // -1: the encoder counts down for positive rotation
};

template <typename T = double>
struct EncoderSample {
  std::uint32_t count{};       // 0 .. counts_per_rev - 1
  std::int64_t total_count{};  // multi-turn
  T angle_mech_rad{};          // count * 2 pi / cpr
  bool valid{true};
};

template <typename T = double>
class Encoder {
 public:
  explicit Encoder(const EncoderParams<T>& p) : p_(p) {}
  const EncoderParams<T>& params() const { return p_; }

  EncoderSample<T> sample(const PmsmState<T>& s) {
    if (lost_) {
      EncoderSample<T> bad = last_;
      bad.valid = false;
      return bad;
    }
    if (frozen_ && has_last_) return last_;
    const auto cpr = static_cast<std::int64_t>(p_.counts_per_rev);
    const T two_pi = T(2) * std::numbers::pi_v<T>;
    const T within =
        (static_cast<T>(p_.direction) * s.theta_mech_rad + p_.offset_mech_rad) / two_pi * static_cast<T>(cpr);
    const std::int64_t total = static_cast<std::int64_t>(p_.direction) * s.mech_turns * cpr +
                               static_cast<std::int64_t>(std::floor(within)) + jump_counts_;
    EncoderSample<T> out;
    out.total_count = total;
    std::int64_t c = total % cpr;
    if (c < 0) c += cpr;
    out.count = static_cast<std::uint32_t>(c);
    out.angle_mech_rad = static_cast<T>(c) * two_pi / static_cast<T>(cpr);
    out.valid = true;
    last_ = out;
    has_last_ = true;
    return out;
  }

  // Fault hooks: a frozen encoder repeats its last reading (still flagged valid, as a stuck SPI word
  // would be); a lost one flags every reading invalid; a jump adds counts permanently.
  void freeze(bool on) { frozen_ = on; }
  void lose_signal(bool on) { lost_ = on; }
  void jump(std::int64_t counts) { jump_counts_ += counts; }
  void clear_faults() {
    frozen_ = false;
    lost_ = false;
    jump_counts_ = 0;
  }

 private:
  EncoderParams<T> p_;
  EncoderSample<T> last_{};
  bool has_last_{false};
  bool frozen_{false};
  bool lost_{false};
  std::int64_t jump_counts_{0};
};

template <typename T = double>
struct BusVoltageSensorParams {
  T full_scale_V{T(60)};  // unipolar 0 .. full scale
  int bits{12};
  T gain{T(1)};
  T offset_V{T(0)};
  T noise_rms_V{T(0)};
  std::uint64_t seed{0x5EED0002ULL};
};

template <typename T = double>
struct BusVoltageSample {
  std::uint16_t count{};
  T voltage_V{};
  bool saturated{};
};

template <typename T = double>
class BusVoltageSensor {
 public:
  explicit BusVoltageSensor(const BusVoltageSensorParams<T>& p) : p_(p), noise_(p.seed) {}
  const BusVoltageSensorParams<T>& params() const { return p_; }
  T volts_per_count() const { return p_.full_scale_V / static_cast<T>(std::uint32_t{1} << p_.bits); }

  BusVoltageSample<T> sample(T vbus_V) {
    T v = p_.gain * vbus_V + p_.offset_V;
    if (p_.noise_rms_V > T(0)) v += p_.noise_rms_V * noise_.next();
    const T top = static_cast<T>(std::uint32_t{1} << p_.bits) - T(1);
    const T code = std::floor(v / volts_per_count() + T(0.5));
    const T c = std::clamp(code, T(0), top);
    return {static_cast<std::uint16_t>(c), c * volts_per_count(), code < T(0) || code > top};
  }

 private:
  BusVoltageSensorParams<T> p_;
  GaussianNoise<T> noise_;
};

template <typename T = double>
struct TemperatureSensorParams {
  T offset_C{T(0)};
  T noise_rms_C{T(0)};
  T resolution_C{T(0.1)};  // 0: no quantisation
  std::uint64_t seed{0x5EED0003ULL};
};

// Winding temperature as an embedded thermistor reads it (the winding node of the thermal plant in Pmsm).
template <typename T = double>
class TemperatureSensor {
 public:
  explicit TemperatureSensor(const TemperatureSensorParams<T>& p) : p_(p), noise_(p.seed) {}
  T sample(T winding_temp_C) {
    T t = winding_temp_C + p_.offset_C;
    if (p_.noise_rms_C > T(0)) t += p_.noise_rms_C * noise_.next();
    if (p_.resolution_C > T(0)) t = std::floor(t / p_.resolution_C + T(0.5)) * p_.resolution_C;
    return t;
  }

 private:
  TemperatureSensorParams<T> p_;
  GaussianNoise<T> noise_;
};

}  // namespace focrt::motor
