// SimBus: a CAN-FD bus shared by processes on one machine through a POSIX shared-memory segment
// ("/focrt-can-<name>"), with SocketCAN semantics and a bit-timing model of the real bus. Producers claim a
// global sequence number (fetch_add), fill the slot seq % slot_count and publish it with a per-slot commit
// stamp; every endpoint has its own read cursor, so a reader that falls more than slot_count frames behind
// counts exactly how many it lost. Waiting uses a futex on a word in the segment, never a busy poll.
// It must never block a sender on a slow reader, and never wedge readers on a producer that died mid-frame:
// a slot left uncommitted past `stale_commit_ns` is skipped and counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "focrt/can/bit_timing.hpp"
#include "focrt/can/bus.hpp"

namespace focrt::can {

struct SimBusConfig {
  std::uint32_t slot_count = 1024;  // power of two: the per-reader queue bound
  BitTiming timing{};
  bool fd = true;                             // FD frames allowed on this bus
  std::int64_t stale_commit_ns = 50'000'000;  // a claimed slot uncommitted this long is given up
};

struct SimBusStats {
  std::uint64_t frames = 0;           // frames published on the bus (data and error)
  std::int64_t busy_ns = 0;           // simulated bus occupancy of those frames at the configured bit rates
  std::int64_t elapsed_ns = 0;        // since the segment was created
  std::uint64_t reclaimed_slots = 0;  // slots taken over from producers that never committed
  [[nodiscard]] double load() const {
    return elapsed_ns > 0 ? static_cast<double>(busy_ns) / static_cast<double>(elapsed_ns) : 0.0;
  }
};

namespace detail {
struct SegmentHeader;
struct Slot;
}  // namespace detail

class SimBus;
struct SimBusOpen {
  std::unique_ptr<SimBus> bus;  // null on failure
  std::string error;            // why, when bus is null
};

// One endpoint is one node: use it from one thread at a time (open one endpoint per thread); any number of
// endpoints in any number of processes may share the bus.
class SimBus final : public Bus {
 public:
  // Creates the segment (fails if it exists) and returns its first endpoint; that endpoint owns the name and
  // unlinks it when destroyed (processes that still have it mapped keep working).
  [[nodiscard]] static SimBusOpen create(std::string_view name, const SimBusConfig& config = {});
  // Attaches a new endpoint to an existing bus (another process, or the same one).
  [[nodiscard]] static SimBusOpen open(std::string_view name);
  // shm_unlink of the bus's segment; false if it did not exist.
  static bool remove(std::string_view name);
  // Unlinks every /focrt-can-* segment whose creating process no longer exists; returns how many.
  static int remove_stale_segments();
  [[nodiscard]] static std::string segment_name(std::string_view name);

  ~SimBus() override;

  [[nodiscard]] Status send(const Frame& frame) override;
  [[nodiscard]] Status receive(Received& out, std::chrono::nanoseconds timeout) override;
  [[nodiscard]] Status set_filters(std::span<const Filter> filters) override;
  [[nodiscard]] Status set_receive_own(bool enabled) override;
  [[nodiscard]] Status set_error_mask(std::uint32_t classes) override;
  [[nodiscard]] Status send_error(const ErrorFrame& error) override;
  [[nodiscard]] BusState bus_state() const override { return state_; }
  [[nodiscard]] BusCounters counters() const override { return counters_; }
  [[nodiscard]] bool fd_enabled() const override;

  [[nodiscard]] SimBusStats stats() const;
  [[nodiscard]] std::uint32_t endpoint_id() const { return endpoint_id_; }
  [[nodiscard]] std::uint32_t slot_count() const;

  // Test hook for the crashed-producer path: claims the next sequence number and never commits it, exactly
  // what a producer killed between claim and commit leaves behind.
  void abandon_claim_for_test();
  // Test hooks for a stalled (not dead) producer: claim a sequence number now, publish it later.
  [[nodiscard]] std::uint64_t claim_for_test();
  [[nodiscard]] Status publish_claimed_for_test(std::uint64_t seq, const Frame& frame);

 private:
  SimBus(void* base, std::size_t size, bool owner, std::string segment);
  [[nodiscard]] Status publish(std::uint32_t kind, const Frame& frame, const ErrorFrame* error);
  [[nodiscard]] Status write_slot(std::uint64_t seq, std::uint32_t kind, const Frame& frame,
                                  const ErrorFrame* error, std::int64_t now, std::int64_t arrival);
  void wait_for_publish(std::uint32_t seen_word, std::int64_t deadline_ns, std::int64_t cap_ns);

  detail::SegmentHeader* header_ = nullptr;
  detail::Slot* slots_ = nullptr;
  std::size_t map_size_ = 0;
  bool owner_ = false;
  std::string segment_;
  std::uint32_t endpoint_id_ = 0;
  std::uint64_t cursor_ = 0;
  std::uint64_t stale_seq_ = ~0ULL;  // sequence number the cursor is waiting on since stale_since_ns_
  std::int64_t stale_since_ns_ = 0;
  std::vector<Filter> filters_{Filter{0, 0, false, false}};  // SocketCAN default: accept everything
  bool receive_own_ = false;
  std::uint32_t error_mask_ = 0;
  BusState state_ = BusState::kErrorActive;
  BusCounters counters_{};
};

}  // namespace focrt::can
