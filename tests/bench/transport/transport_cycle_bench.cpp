// The 12-motor command+query cycle of sim_quadruped.yaml on two simulated CAN-FD buses (6 motors each),
// with the real TransportCycle on one side and the real simulated controllers (SimRunner: SIL firmware +
// register server + plant, paced to real time, its own receiver threads) on the other, at 1 kHz for a few
// seconds. Prints:
//   - the transport's measured cycle: cycle start -> every reply collected (p50/p99/max), missed replies;
//   - per bus and cycle, the bus-timing figure of the SimBus model (its busy time for the cycle's frames at
//     1 Mbit/s arbitration / 5 Mbit/s data) next to the CAN-FD physical bound for the same frames (ISO
//     11898-1 bit counts with worst-case stuffing) and the exact bit count of those frames;
//   - how far behind real time the simulation ran.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>

#include "focrt/can/bit_timing.hpp"
#include "focrt/can/sim_bus.hpp"
#include "focrt/cli/option_parser.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/periodic_loop.hpp"
#include "focrt/rt/process_setup.hpp"
#include "focrt/sim/sim_runner.hpp"
#include "focrt/transport/cycle.hpp"

namespace fi = focrt::interfaces;
namespace ft = focrt::transport;
namespace fs = focrt::sim;
namespace fc = focrt::can;

int main(int argc, char** argv) {
  // The reply deadline after the cycle start (focrt-can-transport's default: 0.6 of the period).
  std::string deadline_arg;
  focrt::cli::OptionParser cli("bench_transport_cycle",
                               "  The 12-motor command+query cycle on two simulated CAN-FD buses at 1 kHz.");
  cli.positional(&deadline_arg, "DEADLINE_US", false)
      .epilog("  DEADLINE_US: the reply deadline after the cycle start, in us (default 600)\n");
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const auto deadline_us =
      deadline_arg.empty() ? std::optional<std::uint64_t>(600) : focrt::cli::to_unsigned(deadline_arg);
  if (!deadline_us || *deadline_us == 0 || *deadline_us > 1000) {
    std::fprintf(stderr, "bench_transport_cycle: DEADLINE_US needs a whole number 1..1000, got '%s'\n",
                 deadline_arg.c_str());
    return 2;
  }
  const std::int64_t deadline_ns = static_cast<std::int64_t>(*deadline_us) * 1000;
  constexpr int kBuses = 2, kPerBus = 6, kCycles = 3000;
  const fc::BitTiming timing{1'000'000, 5'000'000};
  std::vector<std::unique_ptr<fc::SimBus>> host;
  std::vector<std::unique_ptr<fc::Bus>> rx, tx;
  std::vector<fc::Bus*> host_ptrs;
  for (int b = 0; b < kBuses; ++b) {
    const std::string name = "bench-transport-" + std::to_string(getpid()) + "-" + std::to_string(b);
    fc::SimBusConfig bc;
    bc.timing = timing;
    auto h = fc::SimBus::create(name, bc);
    auto r = fc::SimBus::open(name);
    auto t = fc::SimBus::open(name);
    if (!h.bus || !r.bus || !t.bus) {
      std::fprintf(stderr, "cannot create the simulated buses: %s\n", h.error.c_str());
      return 1;
    }
    host_ptrs.push_back(h.bus.get());
    host.push_back(std::move(h.bus));
    rx.push_back(std::move(r.bus));
    tx.push_back(std::move(t.bus));
  }
  fs::SimRigConfig rc;
  rc.bus_count = kBuses;
  rc.load = fs::SimLoad::kInertia;
  rc.load_inertia_kgm2 = 5e-4;
  rc.load_damping_Nms_rad = 5e-4;
  std::vector<ft::TransportMotor> tm;
  for (int i = 0; i < kBuses * kPerBus; ++i) {
    fs::SimMotor m;
    m.id = static_cast<std::uint8_t>(i + 1);
    m.bus = static_cast<std::size_t>(i / kPerBus);
    m.params = focrt::motor::x4114_class<float>();
    rc.motors.push_back(m);
    tm.push_back({m.id, m.bus, {1, 1.0}});
  }
  auto rig = fs::SimRig::create(rc);
  auto runner = fs::SimRunner::create(*rig.value(), std::move(rx), std::move(tx));
  auto cycle = ft::TransportCycle::create(tm, host_ptrs, {});
  if (!rig || !runner || !cycle) {
    std::fprintf(stderr, "set-up failed\n");
    return 1;
  }
  auto& r = *runner.value();
  auto& t = *cycle;
  // The process table's scheduling: the simulated controllers FIFO 65 on CPU 0 (their receivers inherit it),
  // the transport FIFO 80 on CPU 1; without RT permission both fall back to SCHED_OTHER (reported).
  auto rt_for = [](const char* name, int prio, int cpu) {
    focrt::rt::RtConfig c;
    c.process_name = name;
    c.priority = prio;
    c.cpu = cpu;
    c.allow_non_rt = true;
    return focrt::rt::setup_realtime(c);
  };
  focrt::rt::StopFlag stop;
  bool sim_rt = false;
  std::thread stepper([&] {
    sim_rt = rt_for("bench motor sim", 65, 0).realtime;
    r.start();
    r.run(stop, [](const fs::ChunkInfo&) {});
  });
  const bool transport_rt = rt_for("bench transport", 80, 1).realtime;

  // One stance command per motor, a new sample every cycle (as the supervisor would publish).
  fi::MotorCommands cmds;
  cmds.motor_count = kBuses * kPerBus;
  for (int i = 0; i < kBuses * kPerBus; ++i) {
    auto& c = cmds.motors[static_cast<std::size_t>(i)];
    c.id = static_cast<std::uint8_t>(i + 1);
    c.mode = fi::MotorMode::kPosition;
    c.position_rad = 0.1;
    c.kp_scale = 1.0;
    c.kd_scale = 1.0;
    c.max_torque_Nm = 0.5;
    c.watchdog_timeout_s = 0.05;
  }
  focrt::rt::LatencyHistogram collect;
  fi::MotorStates states;
  std::array<fc::SimBusStats, kBuses> before{};
  for (int b = 0; b < kBuses; ++b)
    before[static_cast<std::size_t>(b)] = host[static_cast<std::size_t>(b)]->stats();
  focrt::rt::PeriodicLoop loop(1'000'000);
  std::uint64_t incomplete = 0;
  int n = 0;
  loop.run([&](const focrt::rt::CycleInfo& info) {
    cmds.seq = static_cast<std::uint64_t>(n + 1);
    cmds.publish_time_ns = focrt::rt::now_ns();
    t.offer_commands(cmds);
    const std::int64_t start = focrt::rt::now_ns();
    t.begin_cycle(start);
    if (!t.collect_replies(info.release_ns + deadline_ns)) ++incomplete;
    collect.record(focrt::rt::now_ns() - start);
    t.finish_cycle(states, focrt::rt::now_ns());
    return ++n < kCycles;
  });
  stop.request();
  stepper.join();
  r.stop();

  std::printf(
      "transport cycle, 12 motors on 2 simulated CAN-FD buses (1/5 Mbit/s), %d cycles at 1 kHz "
      "(transport %s, simulated controllers %s):\n",
      n, transport_rt ? "SCHED_FIFO 80 CPU 1" : "SCHED_OTHER",
      sim_rt ? "SCHED_FIFO 65 CPU 0" : "SCHED_OTHER");
  std::printf(
      "  cycle start -> all 12 replies collected (deadline %lld us): p50 %lld us  p99 %lld us  max %lld us; "
      "incomplete cycles "
      "%llu; "
      "missed replies %llu of %d; overruns %llu\n",
      static_cast<long long>(deadline_ns / 1000), static_cast<long long>(collect.percentile_ns(0.5) / 1000),
      static_cast<long long>(collect.percentile_ns(0.99) / 1000),
      static_cast<long long>(collect.max_ns() / 1000), static_cast<unsigned long long>(incomplete),
      static_cast<unsigned long long>(t.counters().missed_replies), 12 * n,
      static_cast<unsigned long long>(loop.counters().overruns));
  // The frames of one cycle on one bus, rebuilt exactly as the transport builds them and as a controller
  // answers (the reply to the query of the compact format).
  fc::Frame request;
  (void)ft::build_cycle_frame(&cmds.motors[0], {1, 1.0}, 0, 1, ft::compact_wire_format(), request);
  std::optional<fc::Frame> reply;
  rig.value()->on_frame(0, request, [&](const fc::Frame& f) { reply = f; });
  if (!reply) {
    std::fprintf(stderr, "no reply to the cycle frame\n");
    return 1;
  }
  const auto exact = [&](const fc::Frame& f) { return fc::frame_duration_ns(f, timing); };
  const auto bound = [&](const fc::Frame& f) {
    return fc::duration_ns(fc::worst_case_frame_bits(f.fd, f.brs, f.extended, f.len), timing);
  };
  const double exact_us = kPerBus * static_cast<double>(exact(request) + exact(*reply)) / 1000.0;
  const double bound_us = kPerBus * static_cast<double>(bound(request) + bound(*reply)) / 1000.0;
  std::printf("  frames per motor and cycle: command+query %u bytes (id 0x%x, %s), reply %u bytes\n",
              request.len, request.id, request.extended ? "extended" : "standard", reply->len);
  for (int b = 0; b < kBuses; ++b) {
    const auto s = host[static_cast<std::size_t>(b)]->stats();
    const auto& s0 = before[static_cast<std::size_t>(b)];
    const double frames = static_cast<double>(s.frames - s0.frames) / n;
    const double busy_us = static_cast<double>(s.busy_ns - s0.busy_ns) / n / 1000.0;
    std::printf(
        "  bus %d: %.2f frames/cycle; SimBus timing model %.1f us/cycle; CAN-FD bound for the same frames "
        "%.1f us (exact bits %.1f us) = %.0f %% of the 1 ms period\n",
        b, frames, busy_us, bound_us, exact_us, bound_us / 10.0);
  }
  // What the same frames need on a real bus with fewer motors per bus (the cycle must fit the period).
  for (const int per_bus : {3, 4, 6}) {
    std::printf("  %d motors per bus: exact %.0f us, worst-case bound %.0f us per cycle\n", per_bus,
                per_bus * static_cast<double>(exact(request) + exact(*reply)) / 1000.0,
                per_bus * static_cast<double>(bound(request) + bound(*reply)) / 1000.0);
  }
  std::printf(
      "  simulation: behind real time p50 %lld us p99 %lld us max %lld us, late chunks %llu of %llu, "
      "compute per 1 ms chunk p50 %lld us p99 %lld us\n",
      static_cast<long long>(r.lag().percentile_ns(0.5) / 1000),
      static_cast<long long>(r.lag().percentile_ns(0.99) / 1000),
      static_cast<long long>(r.lag().max_ns() / 1000), static_cast<unsigned long long>(r.stats().late_chunks),
      static_cast<unsigned long long>(r.stats().chunks),
      static_cast<long long>(r.compute_time().percentile_ns(0.5) / 1000),
      static_cast<long long>(r.compute_time().percentile_ns(0.99) / 1000));
  return 0;
}
