// stack_socketcan_check: the in-guest verdict on tracking for the SocketCAN stack test (guest.sh). It reads
// the stack's observer rings (MotorStates, SupervisorStatus; it holds nothing of the RT processes'), waits
// until the supervisor runs, lets the joints settle, then for a window checks every MotorStates sample:
//   - the supervisor stays running: no fault of any kind, in particular no stale motor (its own criterion,
//     supervisor.stale_cycles_limit missed replies in a row), so the guest was not overloaded;
//   - every configured motor is in every sample; in each sample where its reply arrived (not stale) it is
//     in position mode (10) with no fault code and its joint position is within --tolerance of the
//     deployment's target at that sample's time, computed here from the schema's definition
//     (position_rad + amplitude_rad·sin(2π t / period_s), t = the sample's CLOCK_MONOTONIC time in
//     seconds), not by the controller's code; a single late reply (stale, its values the previous
//     ones) is counted, not checked;
//   - every motor answered in at least half the samples, and the stack published at least --min-rate
//     samples per second (the window really ran the loop).
// Prints one line per joint and `FOCRT-STACK-TRACK ok` or `FOCRT-STACK-TRACK FAILED: ...`; exit 0 / 1.
//   stack_socketcan_check DEPLOYMENT --settle S --window S --tolerance RAD --min-rate HZ [--wait S]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "can_transport_ports.hpp"
#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/rt/clock.hpp"
#include "supervisor_ports.hpp"

namespace {

namespace fi = focrt::interfaces;

struct Options {
  std::string deployment;
  double settle_s = 2.0;
  double window_s = 5.0;
  double tolerance_rad = 0.05;
  double min_rate_hz = 10.0;
  double wait_s = 120.0;
};

// The deployment's reference for one joint, from the schema (controller.joint.targets[]).
double reference_rad(const focrt::config::JointTarget& t, double t_s) {
  if (t.amplitude_rad == 0.0) return t.position_rad;
  const double phase = 2.0 * std::numbers::pi * std::fmod(t_s, t.period_s) / t.period_s;
  return t.position_rad + t.amplitude_rad * std::sin(phase);
}

struct JointCheck {
  int id = 0;
  std::string joint;
  focrt::config::JointTarget target;
  std::uint64_t samples = 0;
  std::uint64_t missing = 0, stale = 0, not_position = 0, faulted = 0, outside = 0;
  double max_error_rad = 0.0;
  double sum_sq = 0.0;
  double worst_at_s = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  focrt::cli::OptionParser cli("stack_socketcan_check",
                               "  The in-guest verdict on tracking for the SocketCAN stack test (guest.sh).");
  const auto non_negative = focrt::cli::Range::at_least(0.0);
  cli.positional(&o.deployment, "DEPLOYMENT", true)
      .add_double("--settle", "S", &o.settle_s, "let the joints settle S seconds first (default 2)",
                  non_negative)
      .add_double("--window", "S", &o.window_s, "check every sample for S seconds (default 5)",
                  focrt::cli::Range::above(0.0))
      .add_double("--tolerance", "RAD", &o.tolerance_rad, "largest joint error (default 0.05)", non_negative)
      .add_double("--min-rate", "HZ", &o.min_rate_hz, "fewest MotorStates per second (default 10)",
                  non_negative)
      .add_double("--wait", "S", &o.wait_s, "wait up to S seconds for the supervisor to run (default 120)",
                  non_negative);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  auto d = focrt::config::load_deployment(o.deployment);
  if (!d) {
    std::fprintf(stderr, "%s\n", d.error().c_str());
    return 2;
  }
  std::vector<JointCheck> joints;
  for (const auto& m : d->motors) {
    JointCheck j;
    j.id = m.id;
    j.joint = m.joint;
    j.target.joint = m.joint;  // not listed: holds 0 rad
    for (const auto& t : d->controller.joint.targets) {
      if (t.joint == m.joint) j.target = t;
    }
    joints.push_back(j);
  }

  auto states = focrt::ipc::observe(d->robot, focrt::can_transport_ports::kMotorStates);
  auto status = focrt::ipc::observe(d->robot, focrt::supervisor_ports::kSupervisorStatus, 1);
  fi::MotorStates s{};
  fi::SupervisorStatus sup{};
  bool have_sup = false;
  auto poll_status = [&] {
    status.refresh();
    if (status.take_latest(sup) > 0) have_sup = true;
  };

  // Until the supervisor runs (firmware keys pushed and read back, controller heartbeat seen).
  const std::int64_t wait_end = focrt::rt::now_ns() + static_cast<std::int64_t>(o.wait_s * 1e9);
  while (!(have_sup && sup.state == fi::SupervisorState::kRunning)) {
    poll_status();
    if (have_sup && (sup.state == fi::SupervisorState::kFault || sup.state == fi::SupervisorState::kSafe)) {
      std::printf(
          "FOCRT-STACK-TRACK FAILED: supervisor %s before running (reason %d, motor %d, fault code %d)\n",
          fi::supervisor_state_name(sup.state), static_cast<int>(sup.fault_reason),
          static_cast<int>(sup.faulted_motor_id), static_cast<int>(sup.fault_code));
      return 1;
    }
    if (focrt::rt::now_ns() > wait_end) {
      std::printf("FOCRT-STACK-TRACK FAILED: supervisor not running after %.0f s (%s)\n", o.wait_s,
                  have_sup ? fi::supervisor_state_name(sup.state) : "no SupervisorStatus");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::int64_t running_ns = focrt::rt::now_ns();
  std::printf("stack_socketcan_check: supervisor running; settling %.1f s, then checking %.1f s\n",
              o.settle_s, o.window_s);
  std::fflush(stdout);

  // Settle: drain everything published until then.
  const std::int64_t window_start = running_ns + static_cast<std::int64_t>(o.settle_s * 1e9);
  const std::int64_t window_end = window_start + static_cast<std::int64_t>(o.window_s * 1e9);
  std::uint64_t samples = 0;
  std::uint64_t supervisor_not_running = 0;
  std::string failure;
  while (focrt::rt::now_ns() < window_end) {
    states.refresh();
    poll_status();
    if (have_sup && sup.state != fi::SupervisorState::kRunning && focrt::rt::now_ns() >= window_start) {
      ++supervisor_not_running;
      if (failure.empty()) {
        failure = std::string("supervisor ") + fi::supervisor_state_name(sup.state) + " (reason " +
                  std::to_string(static_cast<int>(sup.fault_reason)) + ", motor " +
                  std::to_string(static_cast<int>(sup.faulted_motor_id)) + ", fault code " +
                  std::to_string(static_cast<int>(sup.fault_code)) + ")";
      }
    }
    while (states.take(s)) {
      if (s.sample_time_ns < window_start || s.sample_time_ns >= window_end) continue;
      ++samples;
      const double t_s = static_cast<double>(s.sample_time_ns) * 1e-9;
      for (JointCheck& j : joints) {
        const fi::MotorState* m = nullptr;
        for (std::uint32_t k = 0; k < s.motor_count && k < fi::kMaxMotors; ++k) {
          if (s.motors[k].id == j.id) m = &s.motors[k];
        }
        if (m == nullptr) {
          ++j.missing;
          continue;
        }
        ++j.samples;
        if (m->stale != 0) {
          ++j.stale;
          continue;
        }
        if (m->mode != fi::MotorMode::kPosition) ++j.not_position;
        if (m->fault != 0) ++j.faulted;
        const double err = m->position_rad - reference_rad(j.target, t_s);
        if (!std::isfinite(err) || std::abs(err) > o.tolerance_rad) ++j.outside;
        if (std::isfinite(err)) {
          j.sum_sq += err * err;
          if (std::abs(err) > j.max_error_rad) {
            j.max_error_rad = std::abs(err);
            j.worst_at_s = static_cast<double>(s.sample_time_ns - window_start) * 1e-9;
          }
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the ring holds 256 samples
  }

  const double rate = static_cast<double>(samples) / o.window_s;
  std::printf("stack_socketcan_check: %llu MotorStates samples in %.1f s (%.0f Hz), %llu lost in the ring\n",
              static_cast<unsigned long long>(samples), o.window_s, rate,
              static_cast<unsigned long long>(states.lost()));
  bool ok = failure.empty();
  for (const JointCheck& j : joints) {
    const std::uint64_t fresh = j.samples - j.stale;
    const double rms = fresh ? std::sqrt(j.sum_sq / static_cast<double>(fresh)) : 0.0;
    std::printf(
        "  id %2d %-11s target %+.3f rad (+-%.3f): max |error| %.4f rad (at +%.2f s), rms %.4f rad; "
        "samples %llu, stale %llu, not position mode %llu, faulted %llu, outside %llu, missing %llu\n",
        j.id, j.joint.c_str(), j.target.position_rad, j.target.amplitude_rad, j.max_error_rad, j.worst_at_s,
        rms, static_cast<unsigned long long>(j.samples), static_cast<unsigned long long>(j.stale),
        static_cast<unsigned long long>(j.not_position), static_cast<unsigned long long>(j.faulted),
        static_cast<unsigned long long>(j.outside), static_cast<unsigned long long>(j.missing));
    if (j.samples == 0 || 2 * j.stale > j.samples || j.not_position || j.faulted || j.outside || j.missing) {
      ok = false;
      if (failure.empty()) failure = "joint " + j.joint + " did not track";
    }
  }
  if (rate < o.min_rate_hz) {
    ok = false;
    if (failure.empty()) failure = "MotorStates at " + std::to_string(rate) + " Hz";
  }
  if (ok) {
    std::printf("FOCRT-STACK-TRACK ok\n");
  } else {
    std::printf("FOCRT-STACK-TRACK FAILED: %s\n", failure.c_str());
  }
  return ok ? 0 : 1;
}
