#include "focrt/sim/sim_runner.hpp"

#include "focrt/rt/process_setup.hpp"

#include <linux/futex.h>
#include <pthread.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <climits>

namespace focrt::sim {

namespace {

long futex(std::atomic<std::uint32_t>* word, int op, std::uint32_t value, const timespec* ts) {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(word), op, value, ts, nullptr,
                 FUTEX_BITSET_MATCH_ANY);
}

}  // namespace

rt::Result<std::unique_ptr<SimRunner>> SimRunner::create(SimRig& rig,
                                                         std::vector<std::unique_ptr<can::Bus>> rx,
                                                         std::vector<std::unique_ptr<can::Bus>> tx,
                                                         const SimRunnerOptions& options) {
  using R = rt::Result<std::unique_ptr<SimRunner>>;
  if (rx.size() != rig.config().bus_count || tx.size() != rig.config().bus_count) {
    return R::failure("sim runner: one receive and one send endpoint per bus");
  }
  if (options.chunk_ns <= 0) return R::failure("sim runner: chunk must be positive");
  std::unique_ptr<SimRunner> r(new SimRunner(rig, options));
  for (std::size_t b = 0; b < rx.size(); ++b) {
    // The receiver sees only frames addressed to its controllers (or broadcast), never the replies.
    std::vector<can::Filter> filters;
    for (const SimMotor& m : rig.config().motors) {
      if (m.bus == b) filters.push_back(can::Filter{m.id, 0x7f, false, false});
    }
    filters.push_back(can::Filter{protocol::kBroadcastId, 0x7f, false, false});
    if (rx[b]->set_filters(filters) != can::Status::kOk) return R::failure("sim runner: cannot set filters");
    // The send endpoint never reads: accept nothing, so its queue position never matters.
    if (tx[b]->set_filters({}) != can::Status::kOk) return R::failure("sim runner: cannot set filters");
    r->rings_.push_back(std::make_unique<Ring>());
  }
  r->rx_ = std::move(rx);
  r->tx_ = std::move(tx);
  return R(std::move(r));
}

SimRunner::~SimRunner() {
  stop();
}

void SimRunner::start() {
  if (!threads_.empty()) return;
  stopping_.store(false);
  for (std::size_t b = 0; b < rx_.size(); ++b) threads_.emplace_back([this, b] { receive_loop(b); });
}

void SimRunner::stop() {
  stopping_.store(true);
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void SimRunner::notify() noexcept {
  event_.fetch_add(1, std::memory_order_release);
  futex(&event_, FUTEX_WAKE_PRIVATE, INT_MAX, nullptr);
}

void SimRunner::receive_loop(std::size_t bus) {
  // One FIFO priority above the stepping thread (inherited at creation), so a frame is handed over at
  // once even while the stepping thread computes; without RT scheduling this is a no-op.
  (void)rt::raise_thread_one_fifo_priority();
  Ring& ring = *rings_[bus];
  can::Received r;
  const auto count = options_.thread_allocation_count;
  const std::uint64_t allocations_before = count ? count() : 0;
  while (!stopping_.load(std::memory_order_acquire)) {
    // Bounded waits only so stop() is noticed; the bus wakes us the moment a frame is published.
    if (rx_[bus]->receive(r, std::chrono::milliseconds(50)) != can::Status::kOk) continue;
    if (r.is_error) continue;
    const std::uint64_t head = ring.head.load(std::memory_order_relaxed);
    if (head - ring.tail.load(std::memory_order_acquire) >= kRingSize) {
      ring.overflows.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    ring.frames[head % kRingSize] = r.frame;
    ring.head.store(head + 1, std::memory_order_release);
    notify();
  }
  if (count) receiver_allocations_.fetch_add(count() - allocations_before, std::memory_order_relaxed);
}

std::size_t SimRunner::serve_pending() noexcept {
  std::size_t n = 0;
  for (std::size_t b = 0; b < rings_.size(); ++b) {
    Ring& ring = *rings_[b];
    std::uint64_t tail = ring.tail.load(std::memory_order_relaxed);
    const std::uint64_t head = ring.head.load(std::memory_order_acquire);
    while (tail != head) {
      const can::Frame& f = ring.frames[tail % kRingSize];
      ++stats_.frames_in;
      rig_.on_frame(b, f, [&](const can::Frame& reply) {
        if (tx_[b]->send(reply) == can::Status::kOk) {
          ++stats_.replies_out;
        } else {
          ++stats_.reply_send_failures;
        }
      });
      ++tail;
      ++n;
    }
    ring.tail.store(tail, std::memory_order_release);
  }
  stats_.rx_ring_overflows = 0;
  for (const auto& ring : rings_) stats_.rx_ring_overflows += ring->overflows.load(std::memory_order_relaxed);
  return n;
}

void SimRunner::wait_until(std::int64_t t_ns, const rt::StopFlag& stop) noexcept {
  const timespec deadline = rt::to_timespec(t_ns);
  while (!stop.requested()) {
    const std::uint32_t seen = event_.load(std::memory_order_acquire);
    serve_pending();
    if (rt::now_ns() >= t_ns) return;
    // Sleeps until the release or a hand-over (the word changed since `seen`: returns at once).
    futex(&event_, FUTEX_WAIT_BITSET_PRIVATE, seen, &deadline);
  }
}

}  // namespace focrt::sim
