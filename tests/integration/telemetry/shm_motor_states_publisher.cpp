// Shared-memory side of the telemetry process test: registers with RouDi, then publishes COUNT 12-motor
// MotorStates at 1 kHz (seq 1..COUNT). The telemetry process, started first, reads them from the observer
// ring, which it reads from its first sample because the ring appeared after the reader started.
// Usage: shm_motor_states_publisher ROBOT COUNT
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "can_transport_ports.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/test/program_args.hpp"

namespace fi = focrt::interfaces;

namespace {
using focrt::rt::now_ns;
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args;
  focrt::cli::OptionParser cli(
      "shm_motor_states_publisher",
      "  Publishes COUNT 12-motor MotorStates at 1 kHz (seq 1..COUNT), standing in for "
      "the transport.");
  cli.synopsis({"ROBOT COUNT"}).positionals(&args, "ARG", 2, 2);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const std::string robot = args[0];
  const auto count_arg = focrt::test::whole_arg(cli, "COUNT", args[1], 1'000'000'000);
  if (!count_arg) return 2;
  const int count = static_cast<int>(*count_arg);
  if (auto s = focrt::ipc::init_runtime("telemetry-test-publisher-" + std::to_string(getpid())); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 3;
  }
  // Stands in for focrt-can-transport.
  auto pub = focrt::ipc::create_publisher(robot, focrt::can_transport_ports::kMotorStates);
  if (!pub) return 3;
  std::int64_t t = now_ns();
  int failures = 0;
  std::int64_t worst_publish_ns = 0;
  int late_cycles = 0;  // cycles that started more than 1 ms after their deadline
  for (int k = 1; k <= count; ++k) {
    t += 1'000'000;
    timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    const std::int64_t t0 = now_ns();
    if (t0 - t > 1'000'000) ++late_cycles;
    const bool ok = pub->publish_with([&](fi::MotorStates& m) {
      m.motor_count = 12;
      m.seq = static_cast<std::uint64_t>(k);
      m.sample_time_ns = t;
      for (std::uint32_t i = 0; i < 12; ++i) {
        m.motors[i].id = static_cast<std::uint8_t>(i + 1);
        m.motors[i].position_rad = 0.001 * k;
      }
      m.publish_time_ns = now_ns();
    });
    worst_publish_ns = std::max(worst_publish_ns, now_ns() - t0);
    failures += ok ? 0 : 1;
    if (k % 500 == 0) {
      std::printf("PROGRESS %d\n", k);
      std::fflush(stdout);
    }
  }
  std::printf("PUBLISHED %d failures %d worst_publish_us %.1f late_cycles %d\n", count, failures,
              static_cast<double>(worst_publish_ns) * 1e-3, late_cycles);
  return failures == 0 ? 0 : 1;
}
