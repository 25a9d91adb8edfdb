#include "focrt/ipc/observer_ring.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <linux/futex.h>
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

#include "focrt/rt/clock.hpp"

namespace focrt::ipc {
namespace detail {

constexpr std::uint64_t kMagic = 0x73626f2d7472636fULL;  // "ocrt-obs"
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::uint32_t kWaitingBit = 0x8000'0000u;
constexpr std::size_t kTypeNameCapacity = 48;

// The first cache line never changes between format versions: a writer must be able to tell whether the
// (possibly older) segment it finds still has a live writer before it replaces it.
struct alignas(64) RingHeader {
  std::atomic<std::uint64_t> magic;  // stored last by the creator
  std::uint32_t format_version;
  std::atomic<std::int32_t> writer_pid;  // 0: no writer (it exited cleanly)
  std::uint32_t header_bytes;
  std::uint32_t slot_bytes;
  std::uint32_t slot_count;
  std::uint32_t payload_version;
  std::uint32_t payload_bytes;
  std::uint32_t reserved;
  std::int64_t created_ns;
  alignas(64) char type_name[kTypeNameCapacity];
  // Samples committed in this ring's life: the next sequence number to write. Written by the writer only.
  alignas(64) std::atomic<std::uint64_t> head;
  // Wake word: a counter the writer swaps in after each commit; readers set kWaitingBit before they sleep.
  alignas(64) std::atomic<std::uint32_t> wake;
};

// A slot: stamp 0 = never written; 2·seq+1 = sample seq being written; 2·seq+2 = sample seq committed.
// The payload follows as 64-bit words, copied with relaxed atomics (the stamp makes it a seqlock).
struct SlotHeader {
  std::atomic<std::uint64_t> stamp;
  std::uint64_t reserved;
};

constexpr std::uint64_t committed(std::uint64_t seq) {
  return 2 * seq + 2;
}
constexpr std::uint64_t writing(std::uint64_t seq) {
  return 2 * seq + 1;
}

static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
static_assert(sizeof(std::atomic<std::uint64_t>) == 8 && sizeof(std::atomic<std::uint32_t>) == 4);
static_assert(sizeof(SlotHeader) == 16);

std::size_t words_for(std::uint32_t payload_bytes) {
  return (static_cast<std::size_t>(payload_bytes) + 7) / 8;
}
std::uint32_t slot_bytes_for(std::uint32_t payload_bytes) {
  const std::size_t raw = sizeof(SlotHeader) + 8 * words_for(payload_bytes);
  return static_cast<std::uint32_t>((raw + 63) / 64 * 64);
}
std::size_t segment_bytes(std::uint32_t slot_count, std::uint32_t slot_bytes) {
  return sizeof(RingHeader) + static_cast<std::size_t>(slot_count) * slot_bytes;
}

struct RingMapping {
  void* base = nullptr;
  std::size_t size = 0;
  ino_t inode = 0;
  RingHeader* header() const { return static_cast<RingHeader*>(base); }
  SlotHeader& slot(std::uint64_t seq) const {
    const RingHeader& h = *header();
    char* p = static_cast<char*>(base) + sizeof(RingHeader) +
              static_cast<std::size_t>(seq & (h.slot_count - 1)) * h.slot_bytes;
    return *reinterpret_cast<SlotHeader*>(p);
  }
  static std::atomic<std::uint64_t>* words(SlotHeader& s) {
    return reinterpret_cast<std::atomic<std::uint64_t>*>(reinterpret_cast<char*>(&s) + sizeof(SlotHeader));
  }
  ~RingMapping() {
    if (base != nullptr) munmap(base, size);
  }
};

}  // namespace detail

namespace {

using detail::committed;
using detail::RingHeader;
using detail::RingMapping;
using detail::SlotHeader;
using detail::writing;

using rt::now_ns;

bool process_alive(std::int32_t pid) {
  return pid > 0 && (kill(pid, 0) == 0 || errno != ESRCH);
}

std::uint32_t* futex_addr(std::atomic<std::uint32_t>& word) {
  return reinterpret_cast<std::uint32_t*>(&word);
}

std::string shm_path(const std::string& name) {
  return "/dev/shm" + name;
}

std::string describe(const RingLayout& l) {
  return l.type_name + " v" + std::to_string(l.payload_version) + ", " + std::to_string(l.payload_bytes) +
         " bytes";
}

// What the header says, or why it cannot be read as a ring of `want`.
std::string layout_problem(const RingHeader& h, std::size_t size, const RingLayout& want) {
  if (h.magic.load(std::memory_order_acquire) != detail::kMagic) return "not initialised";
  if (h.format_version != detail::kFormatVersion) {
    return "ring format " + std::to_string(h.format_version) + ", expected " +
           std::to_string(detail::kFormatVersion);
  }
  const std::string have_type(h.type_name, strnlen(h.type_name, detail::kTypeNameCapacity));
  if (have_type != want.type_name || h.payload_version != want.payload_version ||
      h.payload_bytes != want.payload_bytes) {
    return "holds " + have_type + " v" + std::to_string(h.payload_version) + ", " +
           std::to_string(h.payload_bytes) + " bytes; expected " + describe(want);
  }
  if (h.header_bytes != sizeof(RingHeader) || h.slot_bytes != detail::slot_bytes_for(h.payload_bytes) ||
      h.slot_count < 2 || !std::has_single_bit(h.slot_count) ||
      size < detail::segment_bytes(h.slot_count, h.slot_bytes)) {
    return "inconsistent ring geometry";
  }
  return {};
}

struct Mapped {
  std::unique_ptr<RingMapping> map;
  std::string error;
  int err_no = 0;
};

// Maps an existing segment (read-write: readers set the waiting bit). Waits briefly for a creator that is
// still initialising it.
Mapped map_existing(const std::string& name) {
  Mapped out;
  const int fd = shm_open(name.c_str(), O_RDWR, 0);
  if (fd < 0) {
    out.err_no = errno;
    out.error = std::string("shm_open: ") + std::strerror(errno);
    return out;
  }
  struct stat st {};
  for (int i = 0; i < 100; ++i) {
    if (fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= sizeof(RingHeader)) break;
    usleep(1000);
  }
  if (static_cast<std::size_t>(st.st_size) < sizeof(RingHeader)) {
    close(fd);
    out.error = "segment never sized (its creator died while creating it?)";
    return out;
  }
  void* base = mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  if (base == MAP_FAILED) {
    out.err_no = errno;
    out.error = std::string("mmap: ") + std::strerror(errno);
    return out;
  }
  out.map = std::make_unique<RingMapping>();
  out.map->base = base;
  out.map->size = static_cast<std::size_t>(st.st_size);
  out.map->inode = st.st_ino;
  for (int i = 0; i < 100 && out.map->header()->magic.load(std::memory_order_acquire) != detail::kMagic; ++i)
    usleep(1000);
  return out;
}

// Creates a fresh segment; EEXIST is returned in err_no for the caller to handle.
Mapped create_new(const std::string& name, const RingLayout& l) {
  Mapped out;
  const int fd = shm_open(name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0660);
  if (fd < 0) {
    out.err_no = errno;
    out.error = std::string("shm_open: ") + std::strerror(errno);
    return out;
  }
  const std::uint32_t slot_bytes = detail::slot_bytes_for(l.payload_bytes);
  const std::size_t size = detail::segment_bytes(l.slot_count, slot_bytes);
  struct stat st {};
  if (ftruncate(fd, static_cast<off_t>(size)) != 0 || fstat(fd, &st) != 0) {
    out.err_no = errno;
    out.error = std::string("ftruncate: ") + std::strerror(errno);
    close(fd);
    shm_unlink(name.c_str());
    return out;
  }
  void* base = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  if (base == MAP_FAILED) {
    out.err_no = errno;
    out.error = std::string("mmap: ") + std::strerror(errno);
    shm_unlink(name.c_str());
    return out;
  }
  // ftruncate zero-fills: every stamp is 0 ("never written"), head and wake are 0.
  auto* h = static_cast<RingHeader*>(base);
  h->format_version = detail::kFormatVersion;
  h->writer_pid.store(static_cast<std::int32_t>(getpid()), std::memory_order_relaxed);
  h->header_bytes = sizeof(RingHeader);
  h->slot_bytes = slot_bytes;
  h->slot_count = l.slot_count;
  h->payload_version = l.payload_version;
  h->payload_bytes = l.payload_bytes;
  h->created_ns = now_ns();
  std::memcpy(h->type_name, l.type_name.data(), std::min(l.type_name.size(), detail::kTypeNameCapacity - 1));
  h->magic.store(detail::kMagic, std::memory_order_release);
  out.map = std::make_unique<RingMapping>();
  out.map->base = base;
  out.map->size = size;
  out.map->inode = st.st_ino;
  return out;
}

}  // namespace

std::string observer_ring_name(std::string_view robot, std::string_view topic, std::string_view suffix) {
  std::string n("/focrt-obs-");
  n.append(robot).append("-").append(topic);
  if (!suffix.empty()) n.append(".").append(suffix);
  return n;
}

// ---------------------------------------------------------------------------------------------------------
// RingWriter

rt::Result<RingWriter> RingWriter::open(const std::string& name, const RingLayout& l) {
  using R = rt::Result<RingWriter>;
  const std::string what = "observer ring " + name + " (" + describe(l) + ")";
  if (l.slot_count < 2 || !std::has_single_bit(l.slot_count))
    return R::failure(what + ": slot count must be a power of two >= 2");
  if (l.type_name.empty() || l.type_name.size() >= detail::kTypeNameCapacity || l.payload_bytes == 0)
    return R::failure(what + ": bad layout");
  const auto me = static_cast<std::int32_t>(getpid());
  for (int attempt = 0; attempt < 8; ++attempt) {
    Mapped m = create_new(name, l);
    if (m.map) return RingWriter(std::move(m.map), name);
    if (m.err_no != EEXIST) return R::failure(what + ": " + m.error);

    m = map_existing(name);
    if (!m.map) {
      if (m.err_no == ENOENT) continue;  // removed between our two opens
      return R::failure(what + ": " + m.error);
    }
    RingHeader& h = *m.map->header();
    std::int32_t pid = h.writer_pid.load(std::memory_order_acquire);
    if (pid != 0 && pid != me && process_alive(pid)) {
      return R::failure(what + ": process " + std::to_string(pid) +
                        " already writes this ring (one writer per topic and robot)");
    }
    if (pid == me) {
      return R::failure(what + ": this process already writes this ring (one writer per topic and robot)");
    }
    if (layout_problem(h, m.map->size, l).empty()) {
      // A ring of the same layout whose writer is gone: continue it, so readers keep their cursors.
      if (!h.writer_pid.compare_exchange_strong(pid, me, std::memory_order_acq_rel)) continue;
      RingWriter w(std::move(m.map), name);
      // The wake word's counter continues too (readers compare it).
      w.wake_counter_ = w.map_->header()->wake.load(std::memory_order_relaxed) & ~detail::kWaitingBit;
      return w;
    }
    // Another layout (an older build, another type) or never initialised, and nobody writes it: replace it.
    // Readers that have it mapped see the name point at a new segment and re-attach.
    struct stat st {};
    if (::stat(shm_path(name).c_str(), &st) == 0 && st.st_ino == m.map->inode) shm_unlink(name.c_str());
  }
  return R::failure(what + ": could not create or take over the segment (contended)");
}

RingWriter::RingWriter(std::unique_ptr<RingMapping> map, std::string name)
    : map_(std::move(map)), name_(std::move(name)) {}
RingWriter::RingWriter(RingWriter&& o) noexcept
    : map_(std::move(o.map_)), name_(std::move(o.name_)), wake_counter_(o.wake_counter_) {}
RingWriter& RingWriter::operator=(RingWriter&& o) noexcept {
  if (this != &o) {
    release();
    map_ = std::move(o.map_);
    name_ = std::move(o.name_);
    wake_counter_ = o.wake_counter_;
  }
  return *this;
}
RingWriter::~RingWriter() {
  release();
}

void RingWriter::release() noexcept {
  if (!map_) return;
  map_->header()->writer_pid.store(0, std::memory_order_release);
  // Unlink only the segment we wrote: another writer may have replaced the name meanwhile.
  struct stat st {};
  if (::stat(shm_path(name_).c_str(), &st) == 0 && st.st_ino == map_->inode) shm_unlink(name_.c_str());
  map_.reset();
}

void RingWriter::write(const void* payload, std::size_t bytes) noexcept {
  if (commit(payload, bytes)) wake();
}

void RingWriter::wake() noexcept {
  // Shared (not FUTEX_PRIVATE) futex: the word lives in a segment other processes map.
  syscall(SYS_futex, futex_addr(map_->header()->wake), FUTEX_WAKE, INT_MAX, nullptr, nullptr, 0);
}

bool RingWriter::commit(const void* payload, std::size_t bytes) noexcept {
  RingHeader& h = *map_->header();
  const std::uint64_t seq = h.head.load(std::memory_order_relaxed);  // only this writer stores it
  SlotHeader& slot = map_->slot(seq);
  slot.stamp.store(writing(seq), std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  std::atomic<std::uint64_t>* words = RingMapping::words(slot);
  const auto* src = static_cast<const unsigned char*>(payload);
  const std::size_t n = std::min<std::size_t>(bytes, h.payload_bytes);
  const std::size_t full = n / 8;
  for (std::size_t i = 0; i < full; ++i) {
    std::uint64_t w;
    std::memcpy(&w, src + 8 * i, 8);
    words[i].store(w, std::memory_order_relaxed);
  }
  if (n % 8 != 0) {
    std::uint64_t w = 0;
    std::memcpy(&w, src + 8 * full, n % 8);
    words[full].store(w, std::memory_order_relaxed);
  }
  slot.stamp.store(committed(seq), std::memory_order_release);
  h.head.store(seq + 1, std::memory_order_release);
  wake_counter_ = (wake_counter_ + 1) & ~detail::kWaitingBit;
  const std::uint32_t before = h.wake.exchange(wake_counter_, std::memory_order_seq_cst);
  return (before & detail::kWaitingBit) != 0;
}

std::uint64_t RingWriter::written() const noexcept {
  return map_ ? map_->header()->head.load(std::memory_order_relaxed) : 0;
}

// ---------------------------------------------------------------------------------------------------------
// RingReader

RingReader::RingReader(std::string name, RingLayout layout, std::uint32_t backlog)
    : name_(std::move(name)), layout_(std::move(layout)), backlog_(backlog), created_ns_(now_ns()) {
  buffer_.resize(detail::words_for(layout_.payload_bytes));
}
RingReader::RingReader(RingReader&&) noexcept = default;
RingReader& RingReader::operator=(RingReader&&) noexcept = default;
RingReader::~RingReader() = default;

bool RingReader::attach(bool replacement) {
  Mapped m = map_existing(name_);
  if (!m.map) {
    if (m.err_no != ENOENT) error_ = name_ + ": " + m.error;
    return false;
  }
  const std::string problem = layout_problem(*m.map->header(), m.map->size, layout_);
  if (!problem.empty()) {
    const std::string e = name_ + ": " + problem;
    if (e != error_) ++counters_.layout_mismatches;
    error_ = e;
    return false;
  }
  map_ = std::move(m.map);
  error_.clear();
  const RingHeader& h = *map_->header();
  const std::uint64_t head = h.head.load(std::memory_order_acquire);
  // A ring created after this reader was (its writer started later), or replacing one it read, holds only
  // samples this reader has not seen: take all it still has. Otherwise start at the backlog.
  const bool all_new = replacement || h.created_ns >= created_ns_;
  const std::uint64_t back = all_new ? h.slot_count : std::min<std::uint64_t>(backlog_, h.slot_count);
  cursor_ = head > back ? head - back : 0;
  if (replacement) ++counters_.reattached;
  return true;
}

bool RingReader::refresh() {
  if (!map_) return attach(false);
  struct stat st {};
  if (::stat(shm_path(name_).c_str(), &st) != 0) return true;  // writer gone: drain what is mapped
  if (st.st_ino == map_->inode) return true;
  // The name points at another segment (a new writer): finish the old one first, then move over.
  if (pending() > 0) return true;
  std::unique_ptr<RingMapping> old = std::move(map_);
  if (!attach(true)) map_ = std::move(old);
  return true;
}

std::uint64_t RingReader::pending() const noexcept {
  if (!map_) return 0;
  const std::uint64_t head = map_->header()->head.load(std::memory_order_acquire);
  return head > cursor_ ? head - cursor_ : 0;
}

bool RingReader::writer_alive() const {
  if (!map_) return false;
  return process_alive(map_->header()->writer_pid.load(std::memory_order_acquire));
}

bool RingReader::take(void* out, std::size_t bytes) noexcept {
  if (!map_) return false;
  const RingHeader& h = *map_->header();
  const std::uint64_t n = h.slot_count;
  const std::size_t words_n = buffer_.size();
  for (;;) {
    const std::uint64_t head = h.head.load(std::memory_order_acquire);
    if (head < cursor_) cursor_ = head;  // cannot happen with one writer per ring; never get stuck on it
    if (head - cursor_ > n) {
      counters_.lost += head - n - cursor_;
      cursor_ = head - n;
    }
    if (cursor_ == head) return false;
    SlotHeader& slot = map_->slot(cursor_);
    const std::uint64_t s1 = slot.stamp.load(std::memory_order_acquire);
    if (s1 != committed(cursor_)) {  // the writer lapped us on this slot since we read head
      ++counters_.lost;
      ++cursor_;
      continue;
    }
    const std::atomic<std::uint64_t>* words = RingMapping::words(slot);
    for (std::size_t i = 0; i < words_n; ++i) buffer_[i] = words[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.stamp.load(std::memory_order_relaxed) != s1) {  // overwritten while we copied it
      ++counters_.lost;
      ++cursor_;
      continue;
    }
    ++cursor_;
    std::memcpy(out, buffer_.data(), std::min<std::size_t>(bytes, layout_.payload_bytes));
    ++counters_.taken;
    return true;
  }
}

bool RingReader::wait_any(std::span<RingReader* const> readers, std::int64_t timeout_ns) {
  const std::int64_t deadline = now_ns() + std::max<std::int64_t>(timeout_ns, 0);
  for (;;) {
    // Announce that we are about to sleep on every attached ring, then look once more: a sample committed
    // after this point either finds the bit set (and wakes us) or changes the word (and FUTEX wait
    // returns at once).
    futex_waitv waits[FUTEX_WAITV_MAX];
    std::uint32_t count = 0;
    for (RingReader* r : readers) {
      if (r == nullptr || !r->map_ || count == FUTEX_WAITV_MAX) continue;
      if (r->pending() > 0) return true;
      std::atomic<std::uint32_t>& wake = r->map_->header()->wake;
      std::uint32_t w = wake.load(std::memory_order_seq_cst);
      while ((w & detail::kWaitingBit) == 0 &&
             !wake.compare_exchange_weak(w, w | detail::kWaitingBit, std::memory_order_seq_cst)) {
      }
      waits[count].val = w | detail::kWaitingBit;
      waits[count].uaddr = reinterpret_cast<std::uintptr_t>(futex_addr(wake));
      waits[count].flags = FUTEX_32;  // shared: no FUTEX_PRIVATE_FLAG
      waits[count].__reserved = 0;
      ++count;
    }
    for (RingReader* r : readers) {
      if (r != nullptr && r->pending() > 0) return true;
    }
    const std::int64_t now = now_ns();
    if (now >= deadline) return false;
    timespec abs{static_cast<time_t>(deadline / 1'000'000'000), static_cast<long>(deadline % 1'000'000'000)};
    if (count == 0) {
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &abs, nullptr);
      return false;
    }
    const long rc = syscall(SYS_futex_waitv, waits, count, 0, &abs, CLOCK_MONOTONIC);
    if (rc < 0 && errno == ENOSYS) {
      // Kernels before 5.16: wait on the first ring only, and look at the others at least every 5 ms.
      const std::int64_t slice = std::min<std::int64_t>(deadline - now, 5'000'000);
      timespec rel{0, static_cast<long>(slice)};
      syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(static_cast<std::uintptr_t>(waits[0].uaddr)),
              FUTEX_WAIT, static_cast<std::uint32_t>(waits[0].val), &rel, nullptr, 0);
    } else if (rc < 0 && errno == ETIMEDOUT) {
      return false;
    }
    // Woken, a word changed before we slept, or a signal: look again.
  }
}

// ---------------------------------------------------------------------------------------------------------

int remove_stale_observer_rings(std::string_view robot) {
  std::string prefix("focrt-obs-");
  if (!robot.empty()) prefix.append(robot).append("-");
  DIR* dir = opendir("/dev/shm");
  if (dir == nullptr) return 0;
  int removed = 0;
  while (dirent* e = readdir(dir)) {
    if (std::strncmp(e->d_name, prefix.c_str(), prefix.size()) != 0) continue;
    const std::string seg = std::string("/") + e->d_name;
    const int fd = shm_open(seg.c_str(), O_RDONLY, 0);
    if (fd < 0) continue;
    struct stat st {};
    bool stale = true;  // too small to hold a header: never initialised
    if (fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= sizeof(RingHeader)) {
      void* base = mmap(nullptr, sizeof(RingHeader), PROT_READ, MAP_SHARED, fd, 0);
      if (base != MAP_FAILED) {
        stale =
            !process_alive(static_cast<const RingHeader*>(base)->writer_pid.load(std::memory_order_acquire));
        munmap(base, sizeof(RingHeader));
      }
    }
    close(fd);
    if (stale && shm_unlink(seg.c_str()) == 0) ++removed;
  }
  closedir(dir);
  return removed;
}

}  // namespace focrt::ipc
