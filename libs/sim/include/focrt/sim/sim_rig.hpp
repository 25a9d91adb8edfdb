// SimRig: the simulated robot hardware of focrt-motor-sim — N SimulatedControllers (SIL firmware + CAN node
// + PMSM plant, firmware/can/host) on their buses, advanced in lock-step one PWM period at a time, with the
// deployment's mechanical load on each joint:
//   none     the rotor alone;
//   inertia  a rigid load J_load, b_load per joint, reflected to the rotor (J/N², b/N²) and integrated by the
//            plant's own mechanics;
//   leg      the two-link leg with gravity (two_link_leg.hpp) coupling hip and knee: the leg, with the
//            rotors' reflected inertia and friction, is integrated in double by RK4 over each PWM period
//            under the motors' electromagnetic torques at the period start, and the rotors' motion is then
//            PRESCRIBED (speed locked to the period's mean speed, angle set to the leg's), so the electrical
//            model sees exactly the leg's motion and the leg feels exactly the motors' torque.
// Joint q ↔ rotor θ: θ = direction · gear_ratio · q (the deployment's mapping). This unit owns simulated
// time only; it never paces itself to wall time and never touches a bus (on_frame gets frames, returns
// replies through a callback). After create() nothing allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "focrt/can/frame.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/fw/can/host/simulated_controller.hpp"
#include "focrt/motor/params.hpp"
#include "focrt/protocol/can_id.hpp"
#include "focrt/rt/status.hpp"
#include "focrt/sim/two_link_leg.hpp"

namespace focrt::sim {

using Controller = fw::can::host::SimulatedController<float>;

struct SimMotor {
  std::uint8_t id = 1;
  std::size_t bus = 0;
  int direction = 1;
  double gear_ratio = 1.0;  // rotor revolutions per joint revolution
  motor::MotorParams<float> params{};
};

enum class SimLoad : std::uint8_t { kNone, kInertia, kLeg };

struct SimRigConfig {
  std::vector<SimMotor> motors;
  std::size_t bus_count = 1;
  SimLoad load = SimLoad::kNone;
  double load_inertia_kgm2 = 0.0;               // kInertia: per joint
  double load_damping_Nms_rad = 0.0;            // kInertia: per joint
  TwoLinkLegParams leg{};                       // kLeg (extra_inertia is filled in from the rotors)
  std::array<std::size_t, 2> leg_motors{0, 1};  // kLeg: indices of hip and knee in `motors`
  double pwm_rate_Hz = 40000.0;
  double bus_voltage_V = 24.0;
  int plant_substeps = 1;  // RK4 substeps per PWM period in the plant
};

// The preset of a deployment motor (`sim_preset`), nullopt if unknown.
[[nodiscard]] std::optional<motor::MotorParams<float>> preset_params(const std::string& name);
// The rig a deployment describes (motor order = deployment order; the leg's hip and knee are the
// motors whose joint names are "hip" and "knee", else the first two motors).
[[nodiscard]] rt::Result<SimRigConfig> rig_config_from(const config::Deployment& d, int plant_substeps = 1);

class SimRig {
 public:
  static rt::Result<std::unique_ptr<SimRig>> create(const SimRigConfig& config);

  // Firmware main loop: one frame received on `bus`; every controller on that bus it is addressed to
  // (or all of them, for broadcast) serves it now, and send(const can::Frame&) gets each reply.
  template <class Send>
  std::size_t on_frame(std::size_t bus, const can::Frame& frame, Send&& send) {
    const std::uint8_t dest = protocol::parse_can_id(frame.id).destination;
    std::size_t replies = 0;
    if (bus >= by_bus_.size()) return 0;
    for (const std::size_t i : by_bus_[bus]) {
      if (dest != protocol::kBroadcastId && dest != config_.motors[i].id) continue;
      if (const auto reply = controllers_[i]->on_frame(frame)) {
        send(*reply);
        ++replies;
      }
    }
    ++frames_served_;
    return replies;
  }

  // One PWM period of every controller (ISR + plant), the leg coupled.
  void step_period();
  void run_periods(std::uint32_t n) {
    for (std::uint32_t k = 0; k < n; ++k) step_period();
  }
  [[nodiscard]] std::uint32_t periods_per_ms() const { return periods_per_ms_; }
  [[nodiscard]] double period_s() const { return 1.0 / config_.pwm_rate_Hz; }
  [[nodiscard]] double time_s() const { return static_cast<double>(periods_) / config_.pwm_rate_Hz; }
  [[nodiscard]] std::uint64_t periods() const { return periods_; }

  // Truth (not what the encoder reports): joint angle and speed of motor i.
  [[nodiscard]] double joint_position_rad(std::size_t i) const;
  [[nodiscard]] double joint_velocity_rad_s(std::size_t i) const;
  // kLeg only: the foot in the hip frame.
  [[nodiscard]] std::optional<Vec2> foot_position_m() const;
  [[nodiscard]] const LegState& leg_state() const { return leg_state_; }
  [[nodiscard]] const TwoLinkLeg* leg() const { return leg_ ? &*leg_ : nullptr; }
  // Sets the leg's joint state (tests: start from a pose), rotors follow.
  void set_leg_state(const LegState& s);

  [[nodiscard]] std::size_t motor_count() const { return controllers_.size(); }
  [[nodiscard]] const SimRigConfig& config() const { return config_; }
  Controller& controller(std::size_t i) { return *controllers_[i]; }
  const Controller& controller(std::size_t i) const { return *controllers_[i]; }
  [[nodiscard]] std::uint64_t frames_served() const { return frames_served_; }

 private:
  explicit SimRig(const SimRigConfig& c) : config_(c) {}
  void prescribe_leg_rotors(const LegState& next);
  void place_leg_rotors();

  SimRigConfig config_;
  std::vector<std::unique_ptr<Controller>> controllers_;
  std::vector<std::vector<std::size_t>> by_bus_;
  std::uint32_t periods_per_ms_ = 40;
  std::uint64_t periods_ = 0;
  std::uint64_t frames_served_ = 0;
  std::optional<TwoLinkLeg> leg_;
  LegState leg_state_{};
};

}  // namespace focrt::sim
