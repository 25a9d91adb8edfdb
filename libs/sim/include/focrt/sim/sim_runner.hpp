// SimRunner: runs a SimRig in real time. Simulated time advances in lock-step chunks of 1 ms (all
// controllers, one PWM period at a time); chunk k is released at wall time t0 + k ms by an absolute-time
// wait, so simulated time never drifts from the wall clock. Frames from the host reach the firmware main
// loops the way a real MCU sees them: one receiver thread per bus blocks on the bus (futex, never a poll)
// and hands frames over through a lock-free ring and a futex word; the stepping thread serves them between
// PWM periods while it computes a chunk and as soon as they arrive while it waits for the next release. So
// a reply leaves within about one period of compute time, not a whole chunk. How far behind real time the
// simulation runs is measured per chunk (release lateness); if it falls more than `resync_ns` behind, the
// grid is re-anchored and the slipped time counted, so a loaded machine degrades visibly, not silently.
// After start() nothing allocates; the stepping thread is the only one that touches the rig.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "focrt/can/bus.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/sim/sim_rig.hpp"

namespace focrt::sim {

struct SimRunnerOptions {
  std::int64_t chunk_ns = 1'000'000;
  std::int64_t resync_ns = 100'000'000;  // behind by more than this: re-anchor the grid
  // The calling thread's heap-allocation count so far (rt::AllocationGuard::thread_allocation_count in an
  // app built with the counting allocator; null: not counted). Each receiver thread reads it once its loop
  // is set up and again when it ends, so receiver_allocations() proves the receivers allocate nothing.
  std::uint64_t (*thread_allocation_count)() noexcept = nullptr;
};

struct SimRunnerStats {
  std::uint64_t chunks = 0;
  std::uint64_t late_chunks = 0;  // chunks whose computation ended after the next release
  std::uint64_t resyncs = 0;
  std::int64_t slipped_ns = 0;  // real time given up by re-anchoring
  std::int64_t behind_ns = 0;   // lateness of the last chunk's release
  std::uint64_t frames_in = 0;
  std::uint64_t replies_out = 0;
  std::uint64_t reply_send_failures = 0;
  std::uint64_t rx_ring_overflows = 0;
};

struct ChunkInfo {
  std::uint64_t chunk = 0;
  std::int64_t release_ns = 0;
  std::int64_t start_ns = 0;  // when its computation began (release + lateness)
  std::int64_t end_ns = 0;
};

class SimRunner {
 public:
  // rx[b]: the endpoint the receiver thread of bus b blocks on; tx[b]: the stepping thread's endpoint for
  // replies. Both must be endpoints of the same bus b of the rig.
  static rt::Result<std::unique_ptr<SimRunner>> create(SimRig& rig, std::vector<std::unique_ptr<can::Bus>> rx,
                                                       std::vector<std::unique_ptr<can::Bus>> tx,
                                                       const SimRunnerOptions& options = {});
  ~SimRunner();

  // Starts the receiver threads (call after rt::setup_realtime so they inherit the CPU and policy; a
  // receiver raises itself one FIFO priority above the stepping thread, so frames are handed over at once).
  void start();
  // Stops and joins the receiver threads. Idempotent.
  void stop();

  // RT: runs chunks until `stop` is requested; after each chunk on_chunk(const ChunkInfo&) runs (publish
  // truth and stats there).
  template <class OnChunk>
  void run(const rt::StopFlag& stop, OnChunk&& on_chunk) {
    std::int64_t t0 = rt::now_ns();
    std::uint64_t k = 0;
    while (!stop.requested()) {
      std::int64_t release = t0 + static_cast<std::int64_t>(k) * options_.chunk_ns;
      wait_until(release, stop);
      if (stop.requested()) break;
      ChunkInfo info;
      info.chunk = k;
      info.start_ns = rt::now_ns();
      const std::int64_t behind = info.start_ns - release;
      if (behind > options_.resync_ns) {
        t0 += behind;
        stats_.slipped_ns += behind;
        ++stats_.resyncs;
        release += behind;
      }
      info.release_ns = release;
      stats_.behind_ns = info.start_ns - release;
      lag_.record(stats_.behind_ns);
      for (std::uint32_t p = 0; p < rig_.periods_per_ms(); ++p) {
        rig_.step_period();
        serve_pending();
      }
      info.end_ns = rt::now_ns();
      compute_.record(info.end_ns - info.start_ns);
      ++stats_.chunks;
      if (info.end_ns > release + options_.chunk_ns) ++stats_.late_chunks;
      on_chunk(info);
      ++k;
    }
  }

  // RT: serves every frame the receivers have handed over. Returns how many.
  std::size_t serve_pending() noexcept;
  // RT: serves frames as they arrive until wall time t_ns.
  void wait_until(std::int64_t t_ns, const rt::StopFlag& stop) noexcept;

  [[nodiscard]] const SimRunnerStats& stats() const noexcept { return stats_; }
  // Heap allocations made by the receiver threads inside their loops (after stop(); -1 when
  // options.thread_allocation_count is null).
  [[nodiscard]] long long receiver_allocations() const noexcept {
    return options_.thread_allocation_count ? static_cast<long long>(receiver_allocations_.load()) : -1;
  }
  // Lateness of each chunk's start behind its release (how far behind real time), and compute time.
  [[nodiscard]] const rt::LatencyHistogram& lag() const noexcept { return lag_; }
  [[nodiscard]] const rt::LatencyHistogram& compute_time() const noexcept { return compute_; }

 private:
  static constexpr std::size_t kRingSize = 512;  // per bus, power of two
  struct Ring {
    std::array<can::Frame, kRingSize> frames{};
    std::atomic<std::uint64_t> head{0};  // written by the receiver
    std::atomic<std::uint64_t> tail{0};  // written by the stepping thread
    std::atomic<std::uint64_t> overflows{0};
  };

  SimRunner(SimRig& rig, const SimRunnerOptions& o) : rig_(rig), options_(o) {}
  void receive_loop(std::size_t bus);
  void notify() noexcept;

  SimRig& rig_;
  SimRunnerOptions options_;
  std::vector<std::unique_ptr<can::Bus>> rx_;
  std::vector<std::unique_ptr<can::Bus>> tx_;
  std::vector<std::unique_ptr<Ring>> rings_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::uint64_t> receiver_allocations_{0};
  alignas(4) std::atomic<std::uint32_t> event_{0};  // futex word: bumped after every hand-over
  SimRunnerStats stats_{};
  rt::LatencyHistogram lag_;
  rt::LatencyHistogram compute_;
};

}  // namespace focrt::sim
