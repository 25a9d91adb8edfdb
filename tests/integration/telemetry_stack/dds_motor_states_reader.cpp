// A DDS motor-state subscriber in its own process, for the whole-stack telemetry tests. It is an ordinary
// consumer of focrt's topic: the QoS of the topic table (reliable, keep-last), the loopback configuration.
//   dds_motor_states_reader follow DOMAIN ROBOT TIMEOUT_S   takes every sample until SIGTERM/SIGINT or the
//       timeout; prints "FIRST <seq>" at the first sample, then at the end
//       "RESULT received <n> first <seq> last <seq> gaps <g> out_of_order <o> duplicates <d>"
//   dds_motor_states_reader idle DOMAIN ROBOT TIMEOUT_S     a matched reliable reader that never takes a
//   sample
// Both print READY once the reader exists and MATCHED once a writer has been discovered. It must never be
// mistaken for a checker of the bridge's own counters: it counts only what arrives on the wire.
#include <signal.h>

#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "focrt/telemetry/endpoint.hpp"
#include "focrt/test/motor_states_subscriber.hpp"
#include "focrt/test/program_args.hpp"

namespace ft = focrt::telemetry;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args;
  focrt::cli::OptionParser cli(
      "dds_motor_states_reader",
      "  A DDS MotorStates reader in its own process: follow takes every sample, idle none.");
  cli.synopsis({"follow|idle DOMAIN ROBOT TIMEOUT_S"}).positionals(&args, "ARG", 4, 4);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const std::string mode = args[0];
  if (mode != "follow" && mode != "idle") {
    std::fprintf(stderr, "dds_motor_states_reader: unknown mode %s (follow or idle)\n", mode.c_str());
    return 2;
  }
  const auto domain = focrt::test::whole_arg(cli, "DOMAIN", args[1], 232);
  const auto timeout_s = focrt::test::number_arg(cli, "TIMEOUT_S", args[3]);
  if (!domain || !timeout_s) return 2;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  ft::DdsConfig config;
  config.domain_id = static_cast<std::uint32_t>(*domain);
  std::string error;
  auto p = ft::Participant::create(config, &error);
  if (!p) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 3;
  }
  auto r = focrt::test::open_motor_states_reader(*p, args[2]);
  if (!r) return 3;

  const dds_time_t deadline = dds_time() + static_cast<dds_duration_t>(*timeout_s * 1e9);
  bool said_matched = false;
  focrt::test::SeqCounter seq;
  while (!g_stop && dds_time() < deadline) {
    if (!said_matched && focrt::test::writer_matched(*r)) {
      said_matched = true;
      std::printf("MATCHED\n");
      std::fflush(stdout);
    }
    if (mode == "idle") {
      dds_sleepfor(DDS_MSECS(20));
      continue;
    }
    if (r->wait(DDS_MSECS(20)) != ft::Status::kOk) continue;
    r->take_each([&](const focrt_msg_MotorStates& s, const dds_sample_info_t&) {
      if (seq.received == 0) {
        std::printf("FIRST %" PRIu64 "\n", s.seq);
        std::fflush(stdout);
      }
      seq.add(s.seq);
    });
  }
  if (mode == "follow") seq.print_result();
  std::fflush(stdout);
  return 0;
}
