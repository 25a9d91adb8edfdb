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
#include <cstdlib>
#include <string>

#include "focrt/telemetry/endpoint.hpp"
#include "focrt/test/motor_states_subscriber.hpp"

namespace ft = focrt::telemetry;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s follow|idle DOMAIN ROBOT TIMEOUT_S\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  if (mode != "follow" && mode != "idle") {
    std::fprintf(stderr, "unknown mode %s\n", argv[1]);
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  ft::DdsConfig config;
  config.domain_id = static_cast<std::uint32_t>(std::atoi(argv[2]));
  std::string error;
  auto p = ft::Participant::create(config, &error);
  if (!p) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 3;
  }
  auto r = focrt::test::open_motor_states_reader(*p, argv[3]);
  if (!r) return 3;

  const dds_time_t deadline = dds_time() + static_cast<dds_duration_t>(std::atof(argv[4]) * 1e9);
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
