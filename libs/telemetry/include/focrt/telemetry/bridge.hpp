// Bridge: the DDS half of focrt-telemetry. The app feeds it every shared-memory sample it takes
// (on_motor_states, on_motor_commands, ...); the bridge converts each to its DDS type, decimates it to the
// topic's configured rate and writes it, and derives fault events. It is shared-memory agnostic (the app
// owns the iceoryx subscribers), so tests drive it directly. Nothing here blocks: writers are keep-last, a
// failed write is counted, never retried. Setpoints are read from DDS only when the deployment enables
// them; when disabled no reader exists at all, so DDS setpoints cannot reach the robot. Not thread-safe:
// call it from one thread. It must never be used from an RT process (it owns the network).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt/telemetry/convert.hpp"
#include "focrt/telemetry/dds_config.hpp"
#include "focrt/telemetry/qos.hpp"
#include "focrt_msgs.h"

namespace focrt::telemetry {

// Admits samples at most at `rate_hz` by their own timestamps. 0 = admit nothing (topic off). A credit
// accrues with the time between samples and each admitted sample spends one period, so the output never
// averages above the rate; a sample is admitted once half a period of credit is there, so a stream at the
// configured rate passes whole with jitter up to a quarter period either way (250 us at 1 kHz), a late
// first sample costs at most one sample, and a faster stream is thinned evenly.
class RateLimiter {
 public:
  RateLimiter() noexcept = default;
  explicit RateLimiter(double rate_hz) noexcept;
  [[nodiscard]] bool admit(std::int64_t t_ns) noexcept;
  [[nodiscard]] bool off() const noexcept { return period_ns_ <= 0; }

 private:
  std::int64_t period_ns_ = 0;
  std::int64_t last_ns_ = 0;
  std::int64_t credit_ns_ = 0;
  bool started_ = false;
};

struct BridgeConfig {
  std::string robot = "robot";
  DdsConfig dds;
  std::vector<JointMapping> joints;  // deployment motors: joint names and motor ids
  std::string frame_id;              // JointState header.frame_id
  std::int32_t state_depth = kDefaultStateDepth;
  // DDS publish rate per topic in Hz: 0 = not published; at or above the shared-memory rate = every sample.
  double motor_states_hz = 100.0;
  double joint_states_hz = 100.0;
  double motor_commands_hz = 100.0;
  double joint_commands_hz = 100.0;
  double supervisor_status_hz = 10.0;  // plus every change of state or fault, whatever the rate
  double loop_stats_hz = 1.0;          // per process
  bool setpoints_enabled = false;
};

struct TopicCounters {
  std::uint64_t received = 0;   // samples handed to the bridge
  std::uint64_t published = 0;  // written to DDS successfully
  std::uint64_t decimated = 0;  // skipped by the rate limit
  std::uint64_t write_failures = 0;
  std::uint64_t rejected = 0;  // wrong message version
};

struct BridgeCounters {
  TopicCounters motor_states, joint_states, motor_commands, joint_commands, supervisor_status, loop_stats,
      faults, setpoints;
};

class Bridge {
 public:
  [[nodiscard]] static std::unique_ptr<Bridge> create(const BridgeConfig& config,
                                                      std::string* error = nullptr);
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  // Each takes one shared-memory sample; `now_ns` (CLOCK_MONOTONIC) becomes dds_publish_time_ns.
  void on_motor_states(const interfaces::MotorStates& s, std::int64_t now_ns) noexcept;
  void on_motor_commands(const interfaces::MotorCommands& s, std::int64_t now_ns) noexcept;
  void on_joint_commands(const interfaces::JointCommands& s, std::int64_t now_ns) noexcept;
  void on_supervisor_status(const interfaces::SupervisorStatus& s, std::int64_t now_ns) noexcept;
  void on_loop_stats(const interfaces::LoopStats& s, std::int64_t now_ns) noexcept;

  // Hands every setpoint sample received since the last call to `fn`; returns how many. Always 0 when
  // setpoints are disabled (there is no reader).
  int take_setpoints(const std::function<void(const focrt_msg_Setpoints&)>& fn);
  [[nodiscard]] bool setpoints_enabled() const noexcept;

  [[nodiscard]] const BridgeCounters& counters() const noexcept;
  // Readers currently matched on the writer of `kind` (start-up messages, tests); 0 for kSetpoints.
  [[nodiscard]] std::uint32_t subscribers(TopicKind kind) const noexcept;

  struct Impl;

 private:
  explicit Bridge(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace focrt::telemetry
