// libFuzzer target: a sequence of CAN frames into one firmware CAN node on the real SIL servo.
// Input: records of [control byte][length byte][payload]; control bit 0 = reply requested, bit 1 = addressed
// to another id, bit 2 = broadcast, bit 6 = run one ISR period (servo + plant) after the frame. Every command
// the node hands to the servo is checked here, independently of the firmware's own limit code, against the
// configuration in force: NaN only where it means "unset", everything else finite and within the limits.
// A violation traps (the fuzzer reports it as a crash); so does any ASan/UBSan finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "focrt/fw/can/can_node.hpp"
#include "focrt/fw/sil/sil_controller.hpp"
#include "focrt/motor/presets.hpp"

namespace {

using T = float;
using focrt::fw::ConfigSetResult;
using focrt::fw::Mode;
using focrt::fw::ServoCommand;
using focrt::fw::ServoConfig;
using focrt::fw::ServoStatus;
using Sil = focrt::fw::sil::SilController<T>;

void require(bool ok) {
  if (!ok) __builtin_trap();
}

// Kt_q = (√3/2)·60/(2π·KV) (docs/conventions.md), in double, not from the firmware's code path.
double torque_limit_Nm(const ServoConfig<T>& c) {
  const double kt =
      std::sqrt(3.0) / 2.0 * 60.0 / (2.0 * 3.141592653589793 * static_cast<double>(c.motor_kv_rpm_V));
  return static_cast<double>(c.peak_current_A) * kt * (1.0 + 1e-5);
}

bool within(T v, double limit) {
  return std::isfinite(v) && std::fabs(static_cast<double>(v)) <= limit;
}

void check_command(const ServoCommand<T>& c, const ServoConfig<T>& cfg) {
  switch (c.mode) {
    case Mode::kStopped:
    case Mode::kVoltageDq:
    case Mode::kCurrent:
    case Mode::kPosition:
    case Mode::kZeroVelocity:
    case Mode::kBrake:
      break;
    default:
      require(false);
  }
  const double i_max = static_cast<double>(cfg.peak_current_A);
  const double v_max = static_cast<double>(cfg.max_voltage_V);
  const double w_max = static_cast<double>(cfg.max_velocity_rev_s);
  const double tau_max = torque_limit_Nm(cfg);
  require(within(c.i_d_A, i_max) && within(c.i_q_A, i_max));
  require(within(c.v_d_V, v_max) && within(c.v_q_V, v_max));
  require(std::isnan(c.position_rev) || std::isfinite(c.position_rev));  // NaN: hold (velocity mode)
  require(within(c.velocity_rev_s, w_max));
  require(within(c.feedforward_Nm, tau_max));
  require(std::isfinite(c.kp_scale) && c.kp_scale >= T(0) && c.kp_scale <= T(1));
  require(std::isfinite(c.kd_scale) && c.kd_scale >= T(0) && c.kd_scale <= T(1));
  require(std::isnan(c.max_torque_Nm) || (c.max_torque_Nm >= T(0) && within(c.max_torque_Nm, tau_max)));
  require(std::isnan(c.velocity_limit_rev_s) ||
          (c.velocity_limit_rev_s > T(0) && within(c.velocity_limit_rev_s, w_max)));
  // Acceleration has no configured ceiling: NaN (default), +inf (moteus "no limit") or a positive value.
  require(std::isnan(c.accel_limit_rev_s2) || c.accel_limit_rev_s2 > T(0));
  // Watchdog: NaN (off), the servo's "default" (< 0: only -1 is ever produced), or a finite timeout.
  require(std::isnan(c.watchdog_timeout_s) || c.watchdog_timeout_s == T(-1) ||
          (std::isfinite(c.watchdog_timeout_s) && c.watchdog_timeout_s >= T(0)));
}

// The real servo behind a checkpoint: every command is checked before it is forwarded.
struct CheckedServo {
  Sil::ServoType* servo;
  void command(const ServoCommand<T>& c) {
    check_command(c, servo->config());
    servo->command(c);
  }
  ServoStatus<T> status() const { return servo->status(); }
  const ServoConfig<T>& config() const { return servo->config(); }
  bool configure(const ServoConfig<T>& c) { return servo->configure(c); }
  ConfigSetResult set_config_value(const char* key, float v) { return servo->set_config_value(key, v); }
};

using Node = focrt::fw::can::CanNode<CheckedServo, T>;

struct Rig {
  Rig()
      : plant(focrt::fw::sil::plant_config_for(focrt::motor::x4114_class<T>())),
        defaults(focrt::fw::sil::servo_config_for(plant)),
        sil(plant, defaults) {}
  focrt::motor::PlantConfig<T> plant;
  ServoConfig<T> defaults;
  Sil sil;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Rig rig;  // the plant and servo persist (construction dominates the cost otherwise)...
  // ...but each input starts from a stopped servo, the default configuration and an erased flash.
  rig.sil.command(ServoCommand<T>{});
  rig.sil.step();
  Node::Flash flash;
  CheckedServo checked{&rig.sil.servo()};
  Node node(checked, 1, flash, rig.defaults);

  std::size_t at = 0;
  while (at + 2 <= size) {
    const std::uint8_t control = data[at];
    std::size_t len = data[at + 1] % 72u;  // up to 71: a few oversize lengths stay reachable
    at += 2;
    if (len > size - at) len = size - at;
    std::uint32_t id = (control & 0x2u) ? 0x0002u : 0x0001u;
    if (control & 0x4u) id = 0x007fu;
    if (control & 0x1u) id |= 0x8000u;
    const auto r = node.poll(id, std::span<const std::uint8_t>(data + at, len));
    // A reply is a valid CAN-FD payload addressed back to the sender.
    if (r.send_reply) {
      require(r.reply.size() <= 64 && focrt::protocol::fd_length_to_dlc(r.reply.size()).has_value());
      require((r.reply_id & 0x7fu) == 0 && ((r.reply_id >> 8) & 0x7fu) == 1);
    }
    at += len;
    if (control & 0x40u) rig.sil.step();
  }
  return 0;
}
