// Observer rings: the read-only way for observers (focrt-telemetry, `focrt status`, the launcher's probe) to
// watch what the RT processes publish, without ever touching the RT processes' iceoryx ports. Each observed
// topic has one POSIX shared-memory ring, "/focrt-obs-<robot>-<topic>[.<suffix>]", written by exactly one
// process: every slot is a seqlock (a stamp made odd while the writer copies the sample in, even when it is
// committed), and each reader keeps its own cursor in its own memory. A reader only reads the ring (it
// writes nothing but a "someone is waiting" bit in the wake word), so a reader that is killed at any
// instruction, stopped, or slow leaves the writer exactly as it was: it can neither stall the writer, nor
// leak a slot, nor hold a lock (there is none). A reader that falls more than the ring behind counts exactly
// how many samples it lost. This is the property iceoryx 2.0's subscriber queues lack (docs/telemetry.md,
// "The take() livelock").
//
// Waking: the writer keeps a 32-bit wake word per ring; a reader about to sleep sets its top bit and waits
// on it with futex_waitv (several rings at once); the writer's publish swaps in the next counter value and
// calls FUTEX_WAKE only if that bit was set. A reader killed while waiting costs the writer one wake, never
// more. Never a busy poll.
//
// RingWriter::write is RT: no allocation, no lock, no syscall except that one FUTEX_WAKE (only when a
// reader is asleep; focrt-telemetry sleeps on the rings only while no data flows). Everything else
// (open, attach, refresh, stale clean-up) allocates or talks to the kernel and belongs in configure or in a
// non-RT observer.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt/rt/status.hpp"

namespace focrt::ipc {

// What a ring holds: checked by readers against what they expect before they read a byte.
struct RingLayout {
  std::string type_name;           // TopicName, e.g. "MotorStates"
  std::uint32_t payload_version;   // the message's kVersion
  std::uint32_t payload_bytes;     // sizeof(message)
  std::uint32_t slot_count = 256;  // power of two >= 2
};

// "/focrt-obs-<robot>-<topic>" or "/focrt-obs-<robot>-<topic>.<suffix>".
std::string observer_ring_name(std::string_view robot, std::string_view topic, std::string_view suffix = "");

namespace detail {
struct RingHeader;
struct RingMapping;
}  // namespace detail

// The one writer of a ring. Creates the segment, or takes over one whose writer died (a restarted process
// continues the same ring, so readers keep their cursors); a segment of another layout left by a dead
// writer is replaced. Fails if a live process already writes the ring. Destroying the writer (clean exit)
// unlinks the segment; readers that still map it drain what is left and then see the name go.
class RingWriter {
 public:
  static rt::Result<RingWriter> open(const std::string& name, const RingLayout& layout);
  RingWriter(RingWriter&&) noexcept;
  RingWriter& operator=(RingWriter&&) noexcept;
  ~RingWriter();

  // RT: copies `bytes` (== layout.payload_bytes) from `payload` into the next slot and publishes it, then
  // wakes the readers asleep on the ring, if any: commit() and, when it returns true, wake().
  void write(const void* payload, std::size_t bytes) noexcept;
  // RT: the two halves of write(), so a publisher can hand its sample to its RT consumers between them
  // and make the wake syscall (tens of µs on a VM) only after that. commit() returns whether a reader is
  // asleep on the ring (then wake() is owed; the bit that said so is cleared).
  [[nodiscard]] bool commit(const void* payload, std::size_t bytes) noexcept;
  void wake() noexcept;

  [[nodiscard]] std::uint64_t written() const noexcept;  // samples in this ring's life (all writers)
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  RingWriter(std::unique_ptr<detail::RingMapping> map, std::string name);
  void release() noexcept;
  std::unique_ptr<detail::RingMapping> map_;
  std::string name_;
  std::uint32_t wake_counter_ = 0;
};

struct RingReaderCounters {
  std::uint64_t taken = 0;
  std::uint64_t lost = 0;               // overwritten before this reader got to them (exact)
  std::uint64_t reattached = 0;         // times the name pointed at a new segment (writer restarted cleanly)
  std::uint64_t layout_mismatches = 0;  // attach attempts refused: another type, version or size
};

// A reader of one ring. Created detached; attaches when the ring appears (refresh()), so observers can
// start before, after or between the writers' lives. Use from one thread.
class RingReader {
 public:
  // `backlog`: on first attach to a ring that already existed when the reader was made, start this many
  // samples before the newest (0 = only new samples; 1 = also the newest one, for "latest state" topics).
  // A ring created after the reader was made is read from its oldest sample: all of it is new.
  RingReader(std::string name, RingLayout layout, std::uint32_t backlog = 0);
  RingReader(RingReader&&) noexcept;
  RingReader& operator=(RingReader&&) noexcept;
  ~RingReader();

  // Not RT: attaches if the ring exists and is not attached yet, and re-attaches (from the start of the
  // new ring) if the name now points at another segment. Returns whether it is attached afterwards. A
  // layout mismatch is reported once in last_error() and counted.
  bool refresh();
  [[nodiscard]] bool attached() const noexcept { return map_ != nullptr; }
  [[nodiscard]] const std::string& last_error() const noexcept { return error_; }

  // Copies the next unread sample into `out` (`bytes` == layout.payload_bytes). False when there is none;
  // `out` is then untouched. Samples overwritten while unread are skipped and counted in lost.
  bool take(void* out, std::size_t bytes) noexcept;
  // Samples written but not read yet (before overflow is accounted).
  [[nodiscard]] std::uint64_t pending() const noexcept;
  // Whether the ring's writer process is alive (false when detached or when the writer exited).
  [[nodiscard]] bool writer_alive() const;

  [[nodiscard]] const RingReaderCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const RingLayout& layout() const noexcept { return layout_; }

  // Waits until one of `readers` has a sample or `timeout_ns` passes (true: something to take). Detached
  // readers are skipped; with none attached it sleeps the timeout. Not RT (observers only).
  static bool wait_any(std::span<RingReader* const> readers, std::int64_t timeout_ns);

 private:
  bool attach(bool replacement);
  std::unique_ptr<detail::RingMapping> map_;
  std::string name_;
  RingLayout layout_;
  std::uint32_t backlog_ = 0;
  std::int64_t created_ns_ = 0;  // CLOCK_MONOTONIC when this reader was made
  std::uint64_t cursor_ = 0;
  std::vector<std::uint64_t> buffer_;
  RingReaderCounters counters_;
  std::string error_;
};

// Unlinks every /focrt-obs-<robot>-* segment (every /focrt-obs-* for an empty robot) whose writer is not
// alive (left by a SIGKILLed process); returns how many. For `focrt launch` before it starts a stack, and
// for tests that kill writers; never while readers may want the data.
int remove_stale_observer_rings(std::string_view robot = "");

// ---- typed front ends

template <class T>
concept ObservedMessage = interfaces::kIsShmMessage<T> && std::is_trivially_copyable_v<T> && requires {
  { T::kObserverRingSlots } -> std::convertible_to<std::uint32_t>;
};

template <ObservedMessage T>
RingLayout ring_layout_for() {
  return RingLayout{interfaces::TopicName<T>::kValue, T::kVersion, static_cast<std::uint32_t>(sizeof(T)),
                    T::kObserverRingSlots};
}

template <ObservedMessage T>
std::string observer_ring_for(std::string_view robot, std::string_view suffix = "") {
  return observer_ring_name(robot, interfaces::TopicName<T>::kValue, suffix);
}

// An observer's typed reader of T's ring for `robot`.
template <ObservedMessage T>
class ObserverReader {
 public:
  explicit ObserverReader(std::string_view robot, std::string_view suffix = "", std::uint32_t backlog = 0)
      : reader_(observer_ring_for<T>(robot, suffix), ring_layout_for<T>(), backlog) {}

  bool refresh() { return reader_.refresh(); }
  bool take(T& out) noexcept { return reader_.take(&out, sizeof(T)); }
  // Drains the ring, leaving the newest sample in out; returns how many were taken.
  std::uint32_t take_latest(T& out) noexcept {
    std::uint32_t n = 0;
    while (take(out)) ++n;
    return n;
  }
  RingReader& ring() noexcept { return reader_; }
  [[nodiscard]] const RingReader& ring() const noexcept { return reader_; }
  [[nodiscard]] std::uint64_t lost() const noexcept { return reader_.counters().lost; }

 private:
  RingReader reader_;
};

}  // namespace focrt::ipc
