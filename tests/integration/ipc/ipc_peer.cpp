// Helper process for the iceoryx integration tests.
//   focrt_ipc_peer publish ROBOT COUNT PERIOD_US MARKER   wait for a subscriber, publish COUNT MotorStates
//                                                         (seq 1..COUNT, motors[0].position_rad = MARKER +
//                                                         seq)
//   focrt_ipc_peer hold ROBOT MARKER                      hold one loaned chunk, publish at 1 kHz until
//   killed
// Exit status: 0 ok, 2 usage, 3 runtime init failed (message on stderr), 4 no subscriber appeared.
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"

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
  if (argc < 3) return 2;
  const std::string mode = argv[1];
  const std::string robot = argv[2];
  const auto status = focrt::ipc::init_runtime("focrt-ipc-peer-" + std::to_string(getpid()));
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.message().c_str());
    return 3;
  }
  auto pub = focrt::ipc::Publisher<MotorStates>::create(robot);
  if (!pub.ok()) return 3;

  if (mode == "publish" && argc == 6) {
    const long count = std::atol(argv[3]);
    const long period_us = std::atol(argv[4]);
    const double marker = std::atof(argv[5]);
    for (int i = 0; i < 500 && !pub->has_subscribers(); ++i) sleep_us(10'000);
    if (!pub->has_subscribers()) return 4;
    for (long seq = 1; seq <= count; ++seq) {
      pub->publish_with([&](MotorStates& m) { fill(m, static_cast<std::uint64_t>(seq), marker); });
      if (period_us > 0) sleep_us(period_us);
    }
    sleep_us(300'000);  // let the subscriber drain before the port goes away
    return 0;
  }
  if (mode == "hold" && argc == 4) {
    const double marker = std::atof(argv[3]);
    // Hold a chunk loaned from a second port until killed: the SIGKILL case of iceoryx issue 2193.
    iox::popo::Publisher<MotorStates> raw(focrt::ipc::service_for<MotorStates>(robot, "held"));
    auto chunk = raw.loan();
    if (chunk.has_error()) return 3;
    for (std::uint64_t seq = 1;; ++seq) {
      pub->publish_with([&](MotorStates& m) { fill(m, seq, marker); });
      sleep_us(1000);
    }
  }
  return 2;
}
