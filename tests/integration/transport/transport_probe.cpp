// A stand-in for the supervisor and for a reader of MotorStates, as its own process (a process registered
// with RouDi is signalled when RouDi stops, so the test process itself never registers).
//   transport_probe ROBOT hold ID POSITION_RAD SECONDS   publish a position hold each ms, report the states
//                                                        and the simulator's truth (SimTruth)
//   transport_probe ROBOT watch SECONDS                   read MotorStates only, report the last ones
//   transport_probe ROBOT diag ID "LINE"                  one DiagnosticRequest, report the reply
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "can_transport_ports.hpp"
#include "focrt/cli/option_parser.hpp"
#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/sim/sim_truth.hpp"
#include "focrt/test/program_args.hpp"
#include "motor_sim_ports.hpp"
#include "supervisor_ports.hpp"

namespace fi = focrt::interfaces;
using focrt::rt::now_ns;

int main(int argc, char** argv) {
  std::vector<std::string> args;
  focrt::cli::OptionParser cli(
      "transport_probe",
      "  A stand-in for the supervisor and for a reader of MotorStates (hold: publish a\n"
      "  position hold each ms; watch: read only; diag: one DiagnosticRequest).");
  cli.synopsis({"ROBOT hold ID POSITION_RAD SECONDS", "ROBOT watch SECONDS", "ROBOT diag ID LINE"})
      .positionals(&args, "ARG", 3, 5);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const std::string robot = args[0];
  const std::string mode = args[1];
  const bool hold = mode == "hold";
  if (!((hold && args.size() == 5) || (mode == "watch" && args.size() == 3) ||
        (mode == "diag" && args.size() == 4))) {
    std::fprintf(stderr,
                 "transport_probe: expected hold ID POSITION_RAD SECONDS, watch SECONDS or diag ID LINE\n");
    return 2;
  }
  const auto id =
      mode == "watch" ? std::optional<std::uint64_t>(0) : focrt::test::whole_arg(cli, "ID", args[2], 127);
  const auto target =
      hold ? focrt::test::number_arg(cli, "POSITION_RAD", args[3]) : std::optional<double>(0.0);
  const auto seconds = mode == "diag" ? std::optional<double>(0.0)
                                      : focrt::test::number_arg(cli, "SECONDS", args[hold ? 4 : 2]);
  if (!id || !target || !seconds) return 2;
  if (!focrt::ipc::init_runtime("transport-probe-" + std::to_string(getpid()))) return 3;
  auto states =
      focrt::ipc::subscribe_to(robot, focrt::can_transport_ports::kMotorStates, {.queue_capacity = 1});
  if (!states) return 3;
  if (mode == "hold" || mode == "watch") {
    // Stands in for the supervisor (the only MotorCommands publisher).
    auto cmds = focrt::ipc::create_publisher(robot, focrt::supervisor_ports::kMotorCommands);
    auto truth = focrt::ipc::subscribe_to(robot, focrt::motor_sim_ports::kSimTruth, {.queue_capacity = 1});
    if (!cmds || !truth) return 3;
    focrt::sim::SimTruth last_truth{};
    std::uint64_t truths = 0;
    fi::MotorStates last{};
    std::uint64_t received = 0;
    const std::int64_t end = now_ns() + static_cast<std::int64_t>(*seconds * 1e9);
    std::uint64_t seq = 0;
    while (now_ns() < end) {
      truths += truth->take_latest(last_truth);
      fi::MotorStates s;
      if (states->take_latest(s) > 0) {
        last = s;
        ++received;
        if (hold) {
          fi::MotorCommands m;
          m.motor_count = 1;
          m.seq = ++seq;
          m.source_seq = s.seq;
          m.source_sample_time_ns = s.sample_time_ns;
          m.publish_time_ns = now_ns();
          m.motors[0].id = static_cast<std::uint8_t>(*id);
          m.motors[0].mode = fi::MotorMode::kPosition;
          m.motors[0].position_rad = *target;
          m.motors[0].kp_scale = 1.0;
          m.motors[0].kd_scale = 1.0;
          m.motors[0].max_torque_Nm = 0.5;
          m.motors[0].watchdog_timeout_s = 0.05;
          cmds->publish(m);
        }
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::printf("RECEIVED %llu seq %llu gaps %llu\n", static_cast<unsigned long long>(received),
                static_cast<unsigned long long>(last.seq),
                static_cast<unsigned long long>(states->sequence_gaps()));
    for (std::uint32_t i = 0; i < last_truth.motor_count && truths > 0; ++i) {
      std::printf("TRUTH %d position %.5f\n", last_truth.joints[i].id, last_truth.joints[i].position_rad);
    }
    for (std::uint32_t i = 0; i < last.motor_count; ++i) {
      const auto& m = last.motors[i];
      std::printf("MOTOR %d mode %d fault %d stale %d position %.5f velocity %.5f\n", m.id,
                  static_cast<int>(m.mode), m.fault, m.stale, m.position_rad, m.velocity_rad_s);
    }
    return 0;
  }
  if (mode == "diag") {
    auto req = focrt::ipc::create_publisher(robot, focrt::supervisor_ports::kDiagnosticRequest);
    auto rep =
        focrt::ipc::subscribe_to(robot, focrt::can_transport_ports::kDiagnosticReply, {.queue_capacity = 4});
    if (!req || !rep) return 3;
    // Wait until the transport has subscribed, then ask.
    const std::int64_t end = now_ns() + 5'000'000'000;
    while (!req->has_subscribers() && now_ns() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    fi::DiagnosticRequest q;
    q.motor_id = static_cast<std::uint8_t>(*id);
    q.seq = 1;
    q.publish_time_ns = now_ns();
    if (!fi::set_request_text(q, args[3])) return 2;
    req->publish(q);
    fi::DiagnosticReply r;
    while (now_ns() < end) {
      if (rep->take(r) && r.seq == 1) {
        std::string text(r.text_view());
        for (auto& c : text) {
          if (c == '\r' || c == '\n') c = ' ';
        }
        std::printf("DIAG result %d ok %d text [%s]\n", static_cast<int>(r.result), r.ok, text.c_str());
        return 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::printf("DIAG none\n");
    return 1;
  }
  return 2;
}
