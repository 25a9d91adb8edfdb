// SimBus between two processes: one-way latency (send timestamp -> blocking receive returned, both
// CLOCK_MONOTONIC) with the receiver asleep in its futex wait between frames, next to the plain
// clock_nanosleep wake-up latency of the same machine (cyclictest's figure) for context; then throughput.
#include <sched.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "focrt/can/sim_bus.hpp"

using namespace focrt::can;
using namespace std::chrono_literals;

namespace {

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until(std::int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

bool try_fifo(int prio) {
  sched_param p{};
  p.sched_priority = prio;
  return sched_setscheduler(0, SCHED_FIFO, &p) == 0;
}

void print_percentiles(const char* what, std::vector<std::int64_t> v) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))]; };
  std::printf("%-44s n=%zu  p50 %7.1f us  p99 %7.1f us  max %7.1f us\n", what, v.size(), at(0.50) / 1e3,
              at(0.99) / 1e3, v.back() / 1e3);
}

constexpr int kLatencyFrames = 3000;
constexpr std::int64_t kPeriodNs = 500'000;
constexpr int kThroughputFrames = 200'000;

}  // namespace

int main() {
  const bool fifo = try_fifo(50);
  mlockall(MCL_CURRENT | MCL_FUTURE);
  std::printf("SimBus two-process benchmark (%s, 1 kHz-style pacing at %lld us)\n",
              fifo ? "SCHED_FIFO 50" : "SCHED_OTHER: no permission for SCHED_FIFO",
              static_cast<long long>(kPeriodNs / 1000));

  // Context: how late does a sleeping thread wake up on this machine at all?
  {
    std::vector<std::int64_t> late;
    std::int64_t next = mono_ns() + kPeriodNs;
    for (int i = 0; i < kLatencyFrames; ++i, next += kPeriodNs) {
      sleep_until(next);
      late.push_back(mono_ns() - next);
    }
    print_percentiles("clock_nanosleep wake-up latency (cyclictest)", late);
  }

  const std::string name = "bench-" + std::to_string(getpid());
  SimBusConfig config;
  config.slot_count = 1 << 16;
  auto bus = SimBus::create(name, config);
  if (!bus.bus) {
    std::fprintf(stderr, "%s\n", bus.error.c_str());
    return 1;
  }
  // Latencies come back from the child through a shared anonymous mapping.
  auto* lat = static_cast<std::int64_t*>(mmap(nullptr, sizeof(std::int64_t) * kLatencyFrames,
                                              PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  auto* rx_done = static_cast<std::int64_t*>(
      mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  const pid_t child = fork();
  if (child == 0) {
    auto rx = SimBus::open(name);
    if (!rx.bus) _exit(1);
    Frame hello;
    hello.id = 0x7ff;
    if (rx.bus->send(hello) != Status::kOk) _exit(2);
    Received r;
    for (int i = 0; i < kLatencyFrames; ++i) {
      if (rx.bus->receive(r, 5s) != Status::kOk) _exit(3);
      std::int64_t sent = 0;
      std::memcpy(&sent, r.frame.data.data(), sizeof(sent));
      lat[i] = r.rx_time_ns - sent;
    }
    // Throughput: receive as fast as the producer sends.
    std::int64_t got = 0;
    const std::int64_t t0 = mono_ns();
    while (got < kThroughputFrames && rx.bus->receive(r, 1s) == Status::kOk) ++got;
    rx_done[0] = got;
    rx_done[1] = mono_ns() - t0;
    rx_done[2] = static_cast<std::int64_t>(rx.bus->counters().rx_overflow);
    _exit(0);
  }
  Received r;
  if (bus.bus->receive(r, 5s) != Status::kOk) return 1;
  Frame f;
  f.id = 0x100;
  f.fd = true;
  f.brs = true;
  f.len = 64;
  std::int64_t next = mono_ns() + kPeriodNs;
  for (int i = 0; i < kLatencyFrames; ++i, next += kPeriodNs) {
    sleep_until(next);
    const std::int64_t now = mono_ns();
    std::memcpy(f.data.data(), &now, sizeof(now));
    if (bus.bus->send(f) != Status::kOk) return 1;
  }
  usleep(100'000);
  const std::int64_t t0 = mono_ns();
  for (int i = 0; i < kThroughputFrames; ++i) {
    if (bus.bus->send(f) != Status::kOk) return 1;
  }
  const std::int64_t send_ns = mono_ns() - t0;
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "receiver process failed (%d)\n", status);
    return 1;
  }
  print_percentiles("SimBus one-way latency, blocking receive",
                    std::vector<std::int64_t>(lat, lat + kLatencyFrames));
  std::printf(
      "SimBus throughput, 64-byte FD frames: sent %.0f frames/s; received %lld of %d at %.0f frames/s, "
      "%lld counted as overflow\n",
      kThroughputFrames / (send_ns / 1e9), static_cast<long long>(rx_done[0]), kThroughputFrames,
      rx_done[0] / (rx_done[1] / 1e9), static_cast<long long>(rx_done[2]));
  const SimBusStats s = bus.bus->stats();
  std::printf(
      "simulated bus: %llu frames, %.1f ms of wire time at 1/5 Mbit/s (%.0f frames/s physical bound)\n",
      static_cast<unsigned long long>(s.frames), s.busy_ns / 1e6, s.frames / (s.busy_ns / 1e9));
  return 0;
}
