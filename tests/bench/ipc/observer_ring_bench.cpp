// Observer rings (ipc/observer_ring.hpp), what an RT publisher pays and what an observer sees: the cost of
// one RingWriter::write of a 12-motor MotorStates (the copy every observed publish adds), with no reader
// and with a reader asleep on the ring (then the write also makes the FUTEX_WAKE syscall); the cost of one
// take; and the wake-up latency from a write at 1 kHz to a reader in another process sleeping in
// RingReader::wait_any (both CLOCK_MONOTONIC), next to which `./dev bench` prints cyclictest's floor.
#include <sched.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/rt/clock.hpp"

namespace fi = focrt::interfaces;
using focrt::ipc::RingReader;
using focrt::ipc::RingWriter;

namespace {

using focrt::rt::now_ns;

void print_percentiles(const char* what, std::vector<std::int64_t> v, double scale, const char* unit) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return static_cast<double>(
        v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]);
  };
  std::printf("%-52s n=%zu  p50 %8.2f %s  p99 %8.2f %s  max %8.2f %s\n", what, v.size(), at(0.50) * scale,
              unit, at(0.99) * scale, unit, static_cast<double>(v.back()) * scale, unit);
}

fi::MotorStates sample(std::uint64_t k) {
  fi::MotorStates m{};
  m.motor_count = 12;
  m.seq = k;
  for (std::uint32_t i = 0; i < 12; ++i) m.motors[i].position_rad = 0.001 * static_cast<double>(k);
  m.publish_time_ns = now_ns();
  return m;
}

}  // namespace

int main() {
  const std::string name = "/focrt-obs-bench" + std::to_string(getpid()) + "-MotorStates";
  const auto layout = focrt::ipc::ring_layout_for<fi::MotorStates>();
  auto w = RingWriter::open(name, layout);
  if (!w) {
    std::fprintf(stderr, "%s\n", w.error().c_str());
    return 1;
  }
  RingWriter& writer = w.value();
  std::printf("MotorStates: %zu bytes, ring of %u slots\n", sizeof(fi::MotorStates), layout.slot_count);

  // 1. write, nobody waiting; then take.
  constexpr int kN = 200'000;
  RingReader reader(name, layout);
  reader.refresh();
  fi::MotorStates m = sample(0), out{};
  std::vector<std::int64_t> wr, tk;
  wr.reserve(kN);
  tk.reserve(kN);
  for (int i = 0; i < kN; ++i) {
    m.seq = static_cast<std::uint64_t>(i);
    const std::int64_t t0 = now_ns();
    writer.write(&m, sizeof m);
    const std::int64_t t1 = now_ns();
    (void)reader.take(&out, sizeof out);
    const std::int64_t t2 = now_ns();
    wr.push_back(t1 - t0);
    tk.push_back(t2 - t1);
  }
  print_percentiles("RingWriter::write, no reader waiting", wr, 1.0, "ns");
  print_percentiles("RingReader::take (copy out + stamp check)", tk, 1.0, "ns");

  // 2. write with a reader (another process) asleep on the ring: the write includes FUTEX_WAKE. 3. wake-up
  // latency, write -> reader running, at 1 kHz.
  constexpr int kWakes = 3000;
  int pipefd[2];
  if (pipe(pipefd) != 0) return 1;
  const pid_t child = fork();
  if (child == 0) {
    close(pipefd[0]);
    RingReader r(name, layout);
    while (!r.refresh()) usleep(1000);
    RingReader* one[] = {&r};
    std::vector<std::int64_t> lat;
    lat.reserve(kWakes);
    fi::MotorStates got{};
    while (static_cast<int>(lat.size()) < kWakes) {
      if (!r.take(&got, sizeof got)) {
        (void)RingReader::wait_any(one, 1'000'000'000);
        continue;
      }
      lat.push_back(now_ns() - got.publish_time_ns);
    }
    if (write(pipefd[1], lat.data(), lat.size() * sizeof(std::int64_t)) < 0) _exit(1);
    _exit(0);
  }
  close(pipefd[1]);
  sched_param sp{};
  sp.sched_priority = 70;
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  usleep(200'000);  // the reader attaches and goes to sleep
  std::vector<std::int64_t> woke_write;
  std::int64_t next = now_ns();
  for (int k = 0; k < kWakes + 50; ++k) {
    next += 1'000'000;
    timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    fi::MotorStates s = sample(static_cast<std::uint64_t>(k));
    const std::int64_t t0 = now_ns();
    s.publish_time_ns = t0;
    writer.write(&s, sizeof s);
    woke_write.push_back(now_ns() - t0);
  }
  std::vector<std::int64_t> lat(kWakes);
  std::size_t got = 0;
  while (got < lat.size() * sizeof(std::int64_t)) {
    const ssize_t n =
        read(pipefd[0], reinterpret_cast<char*>(lat.data()) + got, lat.size() * sizeof(std::int64_t) - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  int status = 0;
  waitpid(child, &status, 0);
  print_percentiles("RingWriter::write, a reader asleep on it (+FUTEX_WAKE)", woke_write, 1.0, "ns");
  if (got == lat.size() * sizeof(std::int64_t)) {
    std::printf("writer %s, reader SCHED_OTHER in another process:\n",
                fifo ? "SCHED_FIFO 70" : "SCHED_OTHER");
    print_percentiles("  write -> reader woken and took it, 1 kHz", lat, 1e-3, "us");
  }
  return 0;
}
