// The supervisor's configuration push: before the supervisor arms, every firmware key the deployment sets
// for a motor (motors[].firmware, in file order) is written with `conf set KEY VALUE` and read back with
// `conf get KEY` over the diagnostic channel focrt-can-transport proxies, one request at a time.
//
// ConfigPusher is the request/answer sequence alone (which line to send now, what an answer means).
// ConfigPush is the whole step as focrt-supervisor runs it, one cycle per step(): it answers every new
// MotorStates with the supervisor's stop commands (and publishes its status) while configuring, sends
// nothing until the transport is up (its first MotorStates), feeds the transport's replies to the pusher
// and sends the next request, and on finish() hands the outcome to the Supervisor: armed, or the safe
// action with kConfigFailed naming the motor. What it reads and publishes goes through ConfigPushPorts
// (the process's iceoryx ports, or a test's fake). Retries: a request with no answer within reply_timeout
// — none at all, or the transport's timeout reply (the controller did not answer on the bus in time) — is
// sent again, up to `attempts` times; an answer decides (an `ERR` answer or a read-back that differs fails
// at once). Every failure names the motor, the line and what happened. Not RT (strings, heap).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/robot/supervisor.hpp"

namespace focrt::robot {

// True when a read-back value equals the pushed one up to the float32 the firmware stores.
bool firmware_value_matches(double pushed, double read_back);

class ConfigPusher {
 public:
  struct Request {
    std::uint8_t motor_id = 0;
    std::uint32_t seq = 0;
    std::string text;
  };
  struct Options {
    std::int64_t reply_timeout_ns = 500'000'000;
    int attempts = 3;
  };

  ConfigPusher() = default;
  ConfigPusher(const config::Deployment& d, const Options& options);

  // The request to send now, if any: the next step, or a retry after a timeout.
  std::optional<Request> poll(std::int64_t now_ns);
  // The controller's answer (ok: the transport's result was kOk).
  void on_reply(std::uint8_t motor_id, std::uint32_t seq, std::string_view text, bool ok,
                std::int64_t now_ns);
  // The transport gave up waiting for the controller's answer to this request: retried like no answer.
  void on_timeout(std::uint8_t motor_id, std::uint32_t seq);

  bool done() const { return step_ >= 2 * items_.size(); }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  std::uint8_t failed_motor() const { return failed_motor_; }
  std::size_t items() const { return items_.size(); }
  // Keys written and read back so far.
  std::size_t confirmed() const { return step_ / 2; }

 private:
  struct Item {
    std::uint8_t motor_id;
    std::string key;
    double value;
  };
  std::string line(const Item& it) const;
  void fail(std::uint8_t motor, std::string message);

  std::vector<Item> items_;
  Options options_{};
  std::size_t step_ = 0;  // 2i: set item i, 2i+1: read it back
  bool waiting_ = false;
  std::uint32_t seq_ = 0;
  std::int64_t sent_ns_ = 0;
  int attempt_ = 0;
  int transport_timeouts_ = 0;  // of the attempts at the current step
  std::string error_;
  std::uint8_t failed_motor_ = 0;
};

// What the push reads and publishes. focrt-supervisor implements it on its ports (supervisor_ports.hpp).
class ConfigPushPorts {
 public:
  virtual ~ConfigPushPorts() = default;
  // The newest MotorStates since the last call; false when none arrived.
  virtual bool take_states(interfaces::MotorStates& out) = 0;
  // Discards the controller's JointCommands that arrived (they wait for `running`).
  virtual void drop_joint_commands() = 0;
  // Publishes the supervisor's commands (stop while configuring); the port stamps seq and time.
  virtual void publish_commands(const interfaces::MotorCommands& cmds, std::int64_t now_ns) = 0;
  // Publishes the supervisor's status now.
  virtual void publish_status(std::int64_t now_ns) = 0;
  // The next diagnostic reply; false when there is none.
  virtual bool take_reply(interfaces::DiagnosticReply& out) = 0;
  virtual void send_request(const interfaces::DiagnosticRequest& request) = 0;
};

class ConfigPush {
 public:
  struct Options {
    ConfigPusher::Options pusher{};
    // How long the transport waits for the controller's answer to one line (DiagnosticRequest.timeout_s);
    // shorter than the pusher's reply timeout, so a lost exchange is reported before the line is resent.
    double exchange_timeout_s = 0.25;
  };

  // Puts the supervisor into configuring. The supervisor and the ports must outlive the push.
  ConfigPush(const config::Deployment& d, Supervisor& supervisor, ConfigPushPorts& ports,
             const Options& options);

  // One cycle at now_ns (the caller waits between cycles). Returns true while the push is under way.
  bool step(std::int64_t now_ns);
  // Hands the outcome to the supervisor, once: armed when every key was written and read back, otherwise
  // (a failure, or a push cut short by a stop request) the safe action naming the motor.
  void finish(std::int64_t now_ns);

  bool done() const { return pusher_.done(); }
  bool failed() const { return pusher_.failed(); }
  std::size_t keys() const { return pusher_.items(); }
  // "24 firmware keys written and read back", "configuration failed: motor 3: ...", or, before the end,
  // "configuration interrupted after 5 of 24 firmware keys".
  std::string summary() const;

 private:
  Supervisor& sup_;
  ConfigPushPorts& ports_;
  Options options_;
  ConfigPusher pusher_;
  bool have_states_ = false;
  bool finished_ = false;
  interfaces::MotorStates states_{};
  interfaces::MotorCommands commands_{};
  interfaces::DiagnosticReply reply_{};
  interfaces::DiagnosticRequest request_{};
};

}  // namespace focrt::robot
