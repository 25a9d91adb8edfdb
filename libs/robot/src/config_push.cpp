#include "focrt/robot/config_push.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace focrt::robot {
namespace {

std::string format_value(double v) {
  // Shortest text that reads back to the same double; the firmware parses it into its float.
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string_view trim_end(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) {
    text.remove_suffix(1);
  }
  return text;
}

// What a transport result other than an answer means, for an error message.
std::string result_text(interfaces::DiagnosticResult r, std::uint8_t motor_id) {
  switch (r) {
    case interfaces::DiagnosticResult::kUnknownMotor:
      return "the transport has no motor " + std::to_string(motor_id) + " in its deployment";
    case interfaces::DiagnosticResult::kBadRequest:
      return "the transport refused the request line";
    case interfaces::DiagnosticResult::kBusError:
      return "the transport could not send the request on the bus";
    case interfaces::DiagnosticResult::kOk:
    case interfaces::DiagnosticResult::kControllerError:
    case interfaces::DiagnosticResult::kTimeout:
      break;
  }
  return "no answer";
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
bool firmware_value_matches(double pushed, double read_back) {
  if (std::isnan(pushed)) return std::isnan(read_back);
  const double as_float = static_cast<double>(static_cast<float>(pushed));
  const double tol = 1e-6 * std::max(1.0, std::abs(as_float));
  return std::abs(read_back - as_float) <= tol || std::abs(read_back - pushed) <= tol;
}

ConfigPusher::ConfigPusher(const config::Deployment& d, const Options& options) : options_(options) {
  for (const config::MotorConfig& m : d.motors) {
    for (const config::FirmwareSetting& s : m.firmware.settings()) {
      items_.push_back(Item{static_cast<std::uint8_t>(m.id), std::string(s.key->key), s.value});
    }
  }
}

std::string ConfigPusher::line(const Item& it) const {
  return step_ % 2 == 0 ? "conf set " + it.key + " " + format_value(it.value) : "conf get " + it.key;
}

void ConfigPusher::fail(std::uint8_t motor, std::string message) {
  failed_motor_ = motor;
  error_ = "motor " + std::to_string(motor) + std::move(message);
}

std::optional<ConfigPusher::Request> ConfigPusher::poll(std::int64_t now_ns) {
  if (done() || failed()) return std::nullopt;
  if (waiting_) {
    if (now_ns - sent_ns_ < options_.reply_timeout_ns) return std::nullopt;
    if (attempt_ >= options_.attempts) {
      const Item& it = items_[step_ / 2];
      const std::string n = std::to_string(options_.attempts);
      if (transport_timeouts_ >= options_.attempts) {
        fail(it.motor_id, " does not answer: the transport timed out waiting for its answer to '" + line(it) +
                              "' on all " + n + " attempts");
      } else if (transport_timeouts_ == 0) {
        fail(it.motor_id, ": no reply from the transport to '" + line(it) + "' after " + n +
                              " attempts (is focrt-can-transport running for this robot?)");
      } else {
        fail(it.motor_id, ": no answer to '" + line(it) + "' after " + n + " attempts (" +
                              std::to_string(transport_timeouts_) + " timed out in the transport)");
      }
      return std::nullopt;
    }
  } else {
    attempt_ = 0;
    transport_timeouts_ = 0;
  }
  const Item& it = items_[step_ / 2];
  Request r;
  r.motor_id = it.motor_id;
  r.seq = ++seq_;
  r.text = line(it);
  waiting_ = true;
  sent_ns_ = now_ns;
  ++attempt_;
  return r;
}

void ConfigPusher::on_timeout(std::uint8_t motor_id, std::uint32_t seq) {
  if (!waiting_ || done() || failed()) return;
  if (motor_id != items_[step_ / 2].motor_id || seq != seq_) return;
  ++transport_timeouts_;  // the request stays outstanding: poll() resends it after the reply timeout
}

void ConfigPusher::on_reply(std::uint8_t motor_id, std::uint32_t seq, std::string_view text, bool ok,
                            std::int64_t /*now_ns*/) {
  if (!waiting_ || done() || failed()) return;
  const Item& it = items_[step_ / 2];
  if (motor_id != it.motor_id || seq != seq_) return;  // a late reply to an earlier attempt
  waiting_ = false;
  text = trim_end(text);
  if (text.rfind("ERR", 0) == 0) {
    fail(it.motor_id, ": '" + line(it) + "' refused: " + std::string(text));
    return;
  }
  if (!ok) {
    fail(it.motor_id, ": '" + line(it) + "' failed: " + std::string(text));
    return;
  }
  if (step_ % 2 == 1) {
    const std::string s(text);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || !firmware_value_matches(it.value, v)) {
      fail(it.motor_id, ": " + it.key + " reads back '" + s + "', pushed " + format_value(it.value));
      return;
    }
  }
  ++step_;
}

// ---------------------------------------------------------------------------------------------------------
ConfigPush::ConfigPush(const config::Deployment& d, Supervisor& supervisor, ConfigPushPorts& ports,
                       const Options& options)
    : sup_(supervisor), ports_(ports), options_(options), pusher_(d, options.pusher) {
  sup_.begin_configuring();
}

bool ConfigPush::step(std::int64_t now_ns) {
  if (finished_ || pusher_.done() || pusher_.failed()) return false;
  if (ports_.take_states(states_)) {
    have_states_ = true;
    if (sup_.on_motor_states(states_, now_ns, commands_)) ports_.publish_commands(commands_, now_ns);
    ports_.publish_status(now_ns);
  }
  ports_.drop_joint_commands();
  if (!have_states_) return true;  // the transport is not up yet: it could not proxy the requests
  while (ports_.take_reply(reply_)) {
    if (reply_.result == interfaces::DiagnosticResult::kTimeout) {
      pusher_.on_timeout(reply_.motor_id, static_cast<std::uint32_t>(reply_.seq));
      continue;
    }
    const std::string_view text = reply_.text_view();
    const bool answered = reply_.result == interfaces::DiagnosticResult::kOk ||
                          reply_.result == interfaces::DiagnosticResult::kControllerError;
    const std::string what =
        answered || !trim_end(text).empty() ? std::string(text) : result_text(reply_.result, reply_.motor_id);
    pusher_.on_reply(reply_.motor_id, static_cast<std::uint32_t>(reply_.seq), what, reply_.ok != 0, now_ns);
  }
  if (auto req = pusher_.poll(now_ns)) {
    request_ = interfaces::DiagnosticRequest{};
    request_.motor_id = req->motor_id;
    request_.seq = req->seq;
    request_.publish_time_ns = now_ns;
    request_.timeout_s = options_.exchange_timeout_s;
    // A line longer than the request's capacity cannot be sent: the key names are the firmware's, far
    // shorter, so this only guards the contract.
    if (!interfaces::set_request_text(request_, req->text)) {
      pusher_.on_reply(req->motor_id, req->seq, "request line too long", false, now_ns);
    } else {
      ports_.send_request(request_);
    }
  }
  return !pusher_.done() && !pusher_.failed();
}

void ConfigPush::finish(std::int64_t now_ns) {
  if (finished_) return;
  finished_ = true;
  sup_.configuration_finished(pusher_.done(), pusher_.failed_motor(), now_ns);
}

std::string ConfigPush::summary() const {
  if (pusher_.done()) return std::to_string(pusher_.items()) + " firmware keys written and read back";
  if (pusher_.failed()) return "configuration failed: " + pusher_.error();
  return "configuration interrupted after " + std::to_string(pusher_.confirmed()) + " of " +
         std::to_string(pusher_.items()) + " firmware keys";
}

}  // namespace focrt::robot
