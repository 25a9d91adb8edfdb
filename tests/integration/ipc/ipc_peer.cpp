// Helper process for the iceoryx integration tests.
//   focrt_ipc_peer publish ROBOT COUNT PERIOD_US MARKER   wait for a subscriber, publish COUNT MotorStates
//                                                         (seq 1..COUNT, motors[0].position_rad = MARKER +
//                                                         seq)
//   focrt_ipc_peer hold ROBOT MARKER                      hold one loaned chunk, publish at 1 kHz until
//   killed
//   focrt_ipc_peer storm ROBOT SUBSCRIBERS                publish back to back, to SUBSCRIBERS subscribers of
//                                                         its own, until killed: most of its time is spent
//                                                         inside a publish, holding the port's lock
//   focrt_ipc_peer receive ROBOT COUNT                    subscribe, exit 0 once COUNT samples arrived
// Exit status: 0 ok, 2 usage, 3 runtime init failed (message on stderr), 4 no subscriber appeared,
// 5 fewer than COUNT samples within 5 s.
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/test/program_args.hpp"

using focrt::interfaces::MotorStates;

namespace {

void sleep_us(long us) {
  const timespec ts{us / 1'000'000, (us % 1'000'000) * 1000};
  nanosleep(&ts, nullptr);
}

void fill(MotorStates& m, std::uint64_t seq, double marker) {
  m.seq = seq;
  m.motor_count = 1;
  m.motors[0].id = 1;
  m.motors[0].stale = 0;
  m.motors[0].position_rad = marker + static_cast<double>(seq);
  m.sample_time_ns = focrt::rt::now_ns();
  m.publish_time_ns = focrt::rt::now_ns();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args;
  focrt::cli::OptionParser cli("focrt_ipc_peer", "  Helper process for the iceoryx integration tests.");
  cli.synopsis({"publish ROBOT COUNT PERIOD_US MARKER", "hold ROBOT MARKER", "storm ROBOT SUBSCRIBERS",
                "receive ROBOT COUNT"})
      .positionals(&args, "ARG", 3, 5);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const std::string mode = args[0];
  const std::string robot = args[1];
  const std::size_t n = mode == "publish" ? 5 : 3;
  if ((mode != "publish" && mode != "hold" && mode != "storm" && mode != "receive") || args.size() != n) {
    std::fprintf(stderr,
                 "focrt_ipc_peer: expected publish ROBOT COUNT PERIOD_US MARKER, hold ROBOT MARKER, storm "
                 "ROBOT SUBSCRIBERS or receive ROBOT COUNT\n");
    return 2;
  }
  // COUNT / SUBSCRIBERS, PERIOD_US, MARKER (0 where the mode has none).
  const auto count = mode == "hold" ? std::optional<std::uint64_t>(0)
                                    : focrt::test::whole_arg(cli, mode == "storm" ? "SUBSCRIBERS" : "COUNT",
                                                             args[2], 1'000'000'000);
  const auto period_us = mode == "publish" ? focrt::test::whole_arg(cli, "PERIOD_US", args[3], 10'000'000)
                                           : std::optional<std::uint64_t>(0);
  const auto marker = mode == "publish" ? focrt::test::number_arg(cli, "MARKER", args[4])
                      : mode == "hold"  ? focrt::test::number_arg(cli, "MARKER", args[2])
                                        : std::optional<double>(0.0);
  if (!count || !period_us || !marker) return 2;
  const auto status = focrt::ipc::init_runtime("focrt-ipc-peer-" + std::to_string(getpid()));
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.message().c_str());
    return 3;
  }
  if (mode == "receive") {
    auto sub = focrt::ipc::Subscriber<MotorStates>::create(robot, {256, 0});
    if (!sub.ok()) return 3;
    MotorStates m;
    long got = 0;
    const std::int64_t deadline = focrt::rt::now_ns() + 5'000'000'000;
    while (got < static_cast<long>(*count) && focrt::rt::now_ns() < deadline) {
      if (sub->take(m)) {
        ++got;
      } else {
        sleep_us(1000);
      }
    }
    std::printf("received %ld\n", got);
    return got >= static_cast<long>(*count) ? 0 : 5;
  }
  auto pub = focrt::ipc::Publisher<MotorStates>::create(robot);
  if (!pub.ok()) return 3;

  if (mode == "publish") {
    for (int i = 0; i < 500 && !pub->has_subscribers(); ++i) sleep_us(10'000);
    if (!pub->has_subscribers()) return 4;
    for (std::uint64_t seq = 1; seq <= *count; ++seq) {
      pub->publish_with([&](MotorStates& m) { fill(m, seq, *marker); });
      if (*period_us > 0) sleep_us(static_cast<long>(*period_us));
    }
    sleep_us(300'000);  // let the subscriber drain before the port goes away
    return 0;
  }
  if (mode == "storm") {
    std::vector<focrt::ipc::Subscriber<MotorStates>> subs;
    for (std::uint64_t i = 0; i < *count; ++i) {
      auto s = focrt::ipc::Subscriber<MotorStates>::create(robot, {1, 0});
      if (!s.ok()) return 3;
      subs.push_back(std::move(*s));
    }
    for (std::uint64_t seq = 1;; ++seq) pub->publish_with([&](MotorStates& m) { fill(m, seq, 0.0); });
  }
  if (mode == "hold") {
    // Hold a chunk loaned from a second port until killed: the SIGKILL case of
    // github.com/eclipse-iceoryx/iceoryx/issues/2193.
    iox::popo::Publisher<MotorStates> raw(focrt::ipc::service_for<MotorStates>(robot, "held"));
    auto chunk = raw.loan();
    if (chunk.has_error()) return 3;
    for (std::uint64_t seq = 1;; ++seq) {
      pub->publish_with([&](MotorStates& m) { fill(m, seq, *marker); });
      sleep_us(1000);
    }
  }
  return 2;
}
