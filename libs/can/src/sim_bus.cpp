#include "focrt/can/sim_bus.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <linux/futex.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <climits>
#include <cstring>
#include <new>

namespace focrt::can {
namespace detail {

constexpr std::uint64_t kMagic = 0x6e61632d7472636fULL;  // "ocrt-can"
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kPayloadWords = 12;
constexpr std::uint32_t kKindData = 0;
constexpr std::uint32_t kKindError = 1;
constexpr std::uint8_t kFlagExtended = 0x01;
constexpr std::uint8_t kFlagFd = 0x02;
constexpr std::uint8_t kFlagBrs = 0x04;
constexpr std::uint8_t kFlagEsi = 0x08;

// The frame as it sits in a slot. Copied in and out as 64-bit words with relaxed atomics: the slot's stamp
// makes the copy a seqlock, so a reader never acts on a torn frame.
struct Payload {
  std::uint32_t sender;
  std::uint32_t kind;
  std::uint32_t id;  // identifier, or the error classes of an error frame
  std::uint8_t flags;
  std::uint8_t len;
  std::uint8_t pad[2];
  std::uint8_t data[kMaxFdLen];
  std::int64_t send_ns;
  std::int64_t arrival_ns;
};
static_assert(sizeof(Payload) == kPayloadWords * 8);

struct alignas(64) SegmentHeader {
  std::atomic<std::uint64_t> magic;  // written last by the creator
  std::uint32_t version;
  std::uint32_t slot_count;
  std::uint32_t slot_size;
  std::int32_t creator_pid;
  std::int64_t created_ns;
  BitTiming timing;
  std::uint32_t fd;
  std::int64_t stale_commit_ns;
  alignas(64) std::atomic<std::uint64_t> claim_seq;   // next sequence number to hand out
  alignas(64) std::atomic<std::uint32_t> futex_word;  // bumped after every commit
  std::atomic<std::uint32_t> waiters;  // readers inside FUTEX_WAIT (skip the wake syscall if 0)
  alignas(64) std::atomic<std::int64_t> bus_free_ns;  // simulated bus timeline
  std::atomic<std::int64_t> busy_ns;
  std::atomic<std::uint64_t> frames;
  std::atomic<std::uint32_t> next_endpoint;
  std::atomic<std::uint64_t> reclaimed;
};

// Stamp of a slot: 0 = never written; 2(seq+1) = seq committed; 2(seq+1)+1 = seq being written.
struct alignas(128) Slot {
  std::atomic<std::uint64_t> stamp;
  std::atomic<std::int64_t> writing_since_ns;
  std::atomic<std::int32_t> writer_pid;
  std::atomic<std::uint64_t> words[kPayloadWords];
};

constexpr std::uint64_t committed(std::uint64_t seq) {
  return 2 * (seq + 1);
}
constexpr std::uint64_t writing(std::uint64_t seq) {
  return 2 * (seq + 1) + 1;
}

static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

}  // namespace detail

namespace {

using detail::committed;
using detail::Payload;
using detail::SegmentHeader;
using detail::Slot;
using detail::writing;

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::size_t segment_size(std::uint32_t slot_count) {
  return sizeof(SegmentHeader) + static_cast<std::size_t>(slot_count) * sizeof(Slot);
}

bool process_alive(std::int32_t pid) {
  return pid > 0 && (kill(pid, 0) == 0 || errno != ESRCH);
}

std::uint32_t* futex_addr(std::atomic<std::uint32_t>& word) {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  return reinterpret_cast<std::uint32_t*>(&word);
}

}  // namespace

std::string SimBus::segment_name(std::string_view name) {
  return "/focrt-can-" + std::string(name);
}

SimBus::SimBus(void* base, std::size_t size, bool owner, std::string segment)
    : header_(static_cast<SegmentHeader*>(base)),
      slots_(reinterpret_cast<Slot*>(static_cast<char*>(base) + sizeof(SegmentHeader))),
      map_size_(size),
      owner_(owner),
      segment_(std::move(segment)) {
  endpoint_id_ = header_->next_endpoint.fetch_add(1, std::memory_order_relaxed) + 1;
  // A new endpoint, like a new socket, sees the frames sent after it joined.
  cursor_ = header_->claim_seq.load(std::memory_order_acquire);
}

SimBus::~SimBus() {
  munmap(header_, map_size_);
  if (owner_) shm_unlink(segment_.c_str());
}

SimBusOpen SimBus::create(std::string_view name, const SimBusConfig& config) {
  if (config.slot_count < 2 || !std::has_single_bit(config.slot_count)) {
    return {nullptr, "SimBus slot_count must be a power of two >= 2"};
  }
  const std::string seg = segment_name(name);
  const int fd = shm_open(seg.c_str(), O_RDWR | O_CREAT | O_EXCL, 0660);
  if (fd < 0) {
    return {nullptr,
            "SimBus '" + seg + "': shm_open failed: " + std::strerror(errno) +
                (errno == EEXIST ? " (remove a stale bus with SimBus::remove_stale_segments())" : "")};
  }
  const std::size_t size = segment_size(config.slot_count);
  if (ftruncate(fd, static_cast<off_t>(size)) != 0) {
    const int e = errno;
    close(fd);
    shm_unlink(seg.c_str());
    return {nullptr, "SimBus '" + seg + "': ftruncate failed: " + std::strerror(e)};
  }
  void* base = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  if (base == MAP_FAILED) {
    shm_unlink(seg.c_str());
    return {nullptr, "SimBus '" + seg + "': mmap failed: " + std::strerror(errno)};
  }
  auto* h = new (base) SegmentHeader{};
  h->version = detail::kVersion;
  h->slot_count = config.slot_count;
  h->slot_size = sizeof(Slot);
  h->creator_pid = static_cast<std::int32_t>(getpid());
  h->created_ns = mono_ns();
  h->timing = config.timing;
  h->fd = config.fd ? 1 : 0;
  h->stale_commit_ns = config.stale_commit_ns;
  h->bus_free_ns.store(0, std::memory_order_relaxed);
  auto* slots = reinterpret_cast<Slot*>(static_cast<char*>(base) + sizeof(SegmentHeader));
  for (std::uint32_t i = 0; i < config.slot_count; ++i) new (&slots[i]) Slot{};
  h->magic.store(detail::kMagic, std::memory_order_release);
  return {std::unique_ptr<SimBus>(new SimBus(base, size, true, seg)), {}};
}

SimBusOpen SimBus::open(std::string_view name) {
  const std::string seg = segment_name(name);
  const int fd = shm_open(seg.c_str(), O_RDWR, 0);
  if (fd < 0)
    return {nullptr, "SimBus '" + seg + "' not found: " + std::strerror(errno) + " (create it first)"};
  struct stat st {};
  // The creator sizes and initialises the segment after shm_open: give it a moment.
  for (int i = 0; i < 200; ++i) {
    if (fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= sizeof(SegmentHeader)) break;
    usleep(1000);
  }
  if (static_cast<std::size_t>(st.st_size) < sizeof(SegmentHeader)) {
    close(fd);
    return {nullptr, "SimBus '" + seg + "': segment too small (creator died while creating it?)"};
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  void* base = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  if (base == MAP_FAILED) return {nullptr, "SimBus '" + seg + "': mmap failed: " + std::strerror(errno)};
  auto* h = static_cast<SegmentHeader*>(base);
  for (int i = 0; i < 200 && h->magic.load(std::memory_order_acquire) != detail::kMagic; ++i) usleep(1000);
  if (h->magic.load(std::memory_order_acquire) != detail::kMagic || h->version != detail::kVersion ||
      h->slot_size != sizeof(Slot) || segment_size(h->slot_count) != size) {
    munmap(base, size);
    return {nullptr, "SimBus '" + seg + "': not a focrt CAN bus of this version"};
  }
  return {std::unique_ptr<SimBus>(new SimBus(base, size, false, seg)), {}};
}

bool SimBus::remove(std::string_view name) {
  return shm_unlink(segment_name(name).c_str()) == 0;
}

int SimBus::remove_stale_segments() {
  DIR* dir = opendir("/dev/shm");
  if (dir == nullptr) return 0;
  int removed = 0;
  while (dirent* e = readdir(dir)) {
    if (std::strncmp(e->d_name, "focrt-can-", 10) != 0) continue;
    const std::string seg = std::string("/") + e->d_name;
    const int fd = shm_open(seg.c_str(), O_RDONLY, 0);
    if (fd < 0) continue;
    struct stat st {};
    bool stale = false;
    if (fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= sizeof(SegmentHeader)) {
      void* base = mmap(nullptr, sizeof(SegmentHeader), PROT_READ, MAP_SHARED, fd, 0);
      if (base != MAP_FAILED) {
        stale = !process_alive(static_cast<const SegmentHeader*>(base)->creator_pid);
        munmap(base, sizeof(SegmentHeader));
      }
    } else {
      stale = true;  // never initialised
    }
    close(fd);
    if (stale && shm_unlink(seg.c_str()) == 0) ++removed;
  }
  closedir(dir);
  return removed;
}

bool SimBus::fd_enabled() const {
  return header_->fd != 0;
}
std::uint32_t SimBus::slot_count() const {
  return header_->slot_count;
}

SimBusStats SimBus::stats() const {
  SimBusStats s;
  s.frames = header_->frames.load(std::memory_order_relaxed);
  s.busy_ns = header_->busy_ns.load(std::memory_order_relaxed);
  s.elapsed_ns = mono_ns() - header_->created_ns;
  s.reclaimed_slots = header_->reclaimed.load(std::memory_order_relaxed);
  return s;
}

Status SimBus::set_filters(std::span<const Filter> filters) {
  filters_.assign(filters.begin(), filters.end());
  return Status::kOk;
}

Status SimBus::set_receive_own(bool enabled) {
  receive_own_ = enabled;
  return Status::kOk;
}

Status SimBus::set_error_mask(std::uint32_t classes) {
  error_mask_ = classes & error_class::kAll;
  return Status::kOk;
}

Status SimBus::send(const Frame& frame) {
  if (!is_valid(frame)) return Status::kInvalidFrame;
  if (frame.fd && header_->fd == 0) return Status::kFdDisabled;
  if (state_ == BusState::kBusOff) return Status::kBusOff;
  return publish(detail::kKindData, frame, nullptr);
}

Status SimBus::send_error(const ErrorFrame& error) {
  Frame none;
  return publish(detail::kKindError, none, &error);
}

void SimBus::abandon_claim_for_test() {
  (void)claim_for_test();
}

Status SimBus::publish(std::uint32_t kind, const Frame& frame, const ErrorFrame* error) {
  SegmentHeader& h = *header_;
  const std::int64_t now = mono_ns();

  // Simulated wire: the frame starts when it is ready and the bus is idle (frames serialised in the order
  // their senders reach this point).
  std::int64_t arrival = now;
  if (kind == detail::kKindData) {
    const std::int64_t d = frame_duration_ns(frame, h.timing);
    std::int64_t free_at = h.bus_free_ns.load(std::memory_order_relaxed);
    std::int64_t start = 0;
    do {
      start = std::max(now, free_at);
    } while (!h.bus_free_ns.compare_exchange_weak(free_at, start + d, std::memory_order_relaxed));
    h.busy_ns.fetch_add(d, std::memory_order_relaxed);
    arrival = start + d - intermission_ns(h.timing);
  }

  const std::uint64_t seq = h.claim_seq.fetch_add(1, std::memory_order_acq_rel);
  return write_slot(seq, kind, frame, error, now, arrival);
}

std::uint64_t SimBus::claim_for_test() {
  return header_->claim_seq.fetch_add(1, std::memory_order_acq_rel);
}

Status SimBus::publish_claimed_for_test(std::uint64_t seq, const Frame& frame) {
  const std::int64_t now = mono_ns();
  return write_slot(seq, detail::kKindData, frame, nullptr, now, now);
}

Status SimBus::write_slot(std::uint64_t seq, std::uint32_t kind, const Frame& frame, const ErrorFrame* error,
                          std::int64_t now, std::int64_t arrival) {
  SegmentHeader& h = *header_;
  const std::uint64_t n = h.slot_count;
  Slot& slot = slots_[seq & (n - 1)];
  const std::uint64_t expected = seq < n ? 0 : committed(seq - n);

  // Take the slot once its previous occupant (seq - n) committed. A previous occupant that never started
  // or whose process died is given up after the stale bound; a live writer gets ten times as long.
  std::int64_t waited_since = 0;
  int spins = 0;
  for (;;) {
    std::uint64_t cur = slot.stamp.load(std::memory_order_acquire);
    if (cur == expected) {
      if (slot.stamp.compare_exchange_strong(cur, writing(seq), std::memory_order_acq_rel)) break;
      continue;
    }
    const bool previous_in_progress = seq >= n && cur == writing(seq - n);
    if (cur > expected && !previous_in_progress) {
      // A later producer reclaimed our slot while we stalled: this frame never reached the bus.
      ++counters_.tx_dropped;
      return Status::kLostSlot;
    }
    const std::int64_t t = mono_ns();
    if (waited_since == 0) waited_since = t;
    const bool in_progress = (cur & 1U) != 0;
    const bool writer_dead = in_progress && !process_alive(slot.writer_pid.load(std::memory_order_relaxed));
    const std::int64_t bound = (in_progress && !writer_dead) ? 10 * h.stale_commit_ns : h.stale_commit_ns;
    if (t - waited_since > bound) {
      if (slot.stamp.compare_exchange_strong(cur, writing(seq), std::memory_order_acq_rel)) {
        h.reclaimed.fetch_add(1, std::memory_order_relaxed);
        break;
      }
      continue;
    }
    // Yield first; then sleep, so a higher-priority producer cannot starve the one it waits for.
    if (++spins < 100) {
      sched_yield();
    } else {
      const timespec pause{0, 20'000};
      nanosleep(&pause, nullptr);
    }
  }
  std::atomic_thread_fence(std::memory_order_release);
  slot.writing_since_ns.store(now, std::memory_order_relaxed);
  slot.writer_pid.store(static_cast<std::int32_t>(getpid()), std::memory_order_relaxed);

  Payload p{};
  p.sender = endpoint_id_;
  p.kind = kind;
  if (kind == detail::kKindError) {
    p.id = error->classes & error_class::kAll;
    std::memcpy(p.data, error->data.data(), error->data.size());
    p.len = static_cast<std::uint8_t>(error->data.size());
  } else {
    p.id = frame.id;
    p.flags = static_cast<std::uint8_t>(
        (frame.extended ? detail::kFlagExtended : 0) | (frame.fd ? detail::kFlagFd : 0) |
        (frame.brs ? detail::kFlagBrs : 0) | (frame.esi ? detail::kFlagEsi : 0));
    p.len = frame.len;
    std::memcpy(p.data, frame.data.data(), frame.len);
  }
  p.send_ns = now;
  p.arrival_ns = arrival;
  std::uint64_t words[detail::kPayloadWords];
  std::memcpy(words, &p, sizeof(p));
  for (std::size_t i = 0; i < detail::kPayloadWords; ++i)
    slot.words[i].store(words[i], std::memory_order_relaxed);

  std::uint64_t mine = writing(seq);
  if (!slot.stamp.compare_exchange_strong(mine, committed(seq), std::memory_order_release)) {
    ++counters_.tx_dropped;
    return Status::kLostSlot;
  }
  h.frames.fetch_add(1, std::memory_order_relaxed);
  h.futex_word.fetch_add(1, std::memory_order_seq_cst);
  if (h.waiters.load(std::memory_order_seq_cst) != 0) {
    syscall(SYS_futex, futex_addr(h.futex_word), FUTEX_WAKE, INT_MAX, nullptr, nullptr, 0);
  }
  if (kind == detail::kKindData) ++counters_.tx_frames;
  return Status::kOk;
}

void SimBus::wait_for_publish(std::uint32_t seen_word, std::int64_t deadline_ns, std::int64_t cap_ns) {
  std::int64_t remaining = std::min(deadline_ns - mono_ns(), cap_ns);
  if (remaining <= 0) return;
  SegmentHeader& h = *header_;
  h.waiters.fetch_add(1, std::memory_order_seq_cst);
  if (h.futex_word.load(std::memory_order_seq_cst) == seen_word) {
    timespec ts{static_cast<time_t>(remaining / 1'000'000'000), static_cast<long>(remaining % 1'000'000'000)};
    // Shared (not FUTEX_PRIVATE) futex: the word lives in a segment mapped by several processes.
    syscall(SYS_futex, futex_addr(h.futex_word), FUTEX_WAIT, seen_word, &ts, nullptr, 0);
  }
  h.waiters.fetch_sub(1, std::memory_order_seq_cst);
}

Status SimBus::receive(Received& out, std::chrono::nanoseconds timeout) {
  SegmentHeader& h = *header_;
  const std::uint64_t n = h.slot_count;
  const std::int64_t deadline = mono_ns() + std::max<std::int64_t>(timeout.count(), 0);
  for (;;) {
    const std::uint32_t seen = h.futex_word.load(std::memory_order_seq_cst);
    const std::uint64_t head = h.claim_seq.load(std::memory_order_acquire);
    if (head - cursor_ > n) {
      // Everything older than the ring has been overwritten: lost to this reader, and counted.
      counters_.rx_overflow += head - n - cursor_;
      cursor_ = head - n;
    }
    if (cursor_ == head) {
      if (mono_ns() >= deadline) return Status::kTimeout;
      wait_for_publish(seen, deadline, deadline - mono_ns());
      continue;
    }
    Slot& slot = slots_[cursor_ & (n - 1)];
    const std::uint64_t s1 = slot.stamp.load(std::memory_order_acquire);
    if (s1 < committed(cursor_) || s1 == writing(cursor_)) {
      // Claimed but not committed yet. A producer that died here would block us forever: give up on this
      // sequence number after the stale bound and count it.
      const std::int64_t t = mono_ns();
      if (stale_seq_ != cursor_) {
        stale_seq_ = cursor_;
        stale_since_ns_ = t;
      }
      // A writer that has started and whose process is alive is only slow: give it ten bounds.
      const bool live_writer =
          s1 == writing(cursor_) && process_alive(slot.writer_pid.load(std::memory_order_relaxed));
      const std::int64_t bound = live_writer ? 10 * h.stale_commit_ns : h.stale_commit_ns;
      if (t - stale_since_ns_ > bound) {
        ++counters_.rx_stale_skipped;
        ++cursor_;
        continue;
      }
      if (t >= deadline) return Status::kTimeout;
      wait_for_publish(seen, deadline, stale_since_ns_ + bound - t + 1);
      continue;
    }
    if (s1 > writing(cursor_)) {  // a later lap of the ring took the slot
      ++counters_.rx_overflow;
      ++cursor_;
      continue;
    }
    std::uint64_t words[detail::kPayloadWords];
    for (std::size_t i = 0; i < detail::kPayloadWords; ++i)
      words[i] = slot.words[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.stamp.load(std::memory_order_relaxed) != s1) {
      ++counters_.rx_overflow;  // overwritten while we copied it
      ++cursor_;
      continue;
    }
    ++cursor_;
    Payload p;
    std::memcpy(&p, words, sizeof(p));
    const bool own = p.sender == endpoint_id_;
    if (own && !receive_own_) continue;
    if (p.kind == detail::kKindError) {
      ErrorFrame e;
      e.classes = p.id;
      std::memcpy(e.data.data(), p.data, e.data.size());
      note_error_frame(e, state_, counters_);
      if ((e.classes & error_mask_) == 0) continue;
      out.is_error = true;
      out.own = own;
      out.error = e;
      out.rx_time_ns = mono_ns();
      out.bus_arrival_ns = p.arrival_ns;
      return Status::kOk;
    }
    Frame f;
    f.id = p.id;
    f.extended = (p.flags & detail::kFlagExtended) != 0;
    f.fd = (p.flags & detail::kFlagFd) != 0;
    f.brs = (p.flags & detail::kFlagBrs) != 0;
    f.esi = (p.flags & detail::kFlagEsi) != 0;
    f.len = std::min<std::uint8_t>(p.len, kMaxFdLen);
    if (!matches_any(filters_, f)) continue;
    std::memcpy(f.data.data(), p.data, f.len);
    out.is_error = false;
    out.own = own;
    out.frame = f;
    out.rx_time_ns = mono_ns();
    out.bus_arrival_ns = p.arrival_ns;
    ++counters_.rx_frames;
    return Status::kOk;
  }
}

}  // namespace focrt::can
