// Observer rings (ipc/observer_ring.hpp): delivery in order, exact loss counts, torn-read rejection, the
// writer's independence from its readers (a reader SIGKILLed at any point), writer restarts, one writer per
// ring, layout checks, waking, stale clean-up, and an allocation-free write.
#include "focrt/ipc/observer_ring.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include "focrt/rt/alloc_guard.hpp"

namespace {

using focrt::ipc::RingLayout;
using focrt::ipc::RingReader;
using focrt::ipc::RingWriter;
using namespace std::chrono_literals;

// A payload whose every word carries the sample number: a torn copy (words from two samples) shows.
struct Sample {
  std::array<std::uint64_t, 37> words;  // 296 bytes: several cache lines
};

Sample make(std::uint64_t k) {
  Sample s;
  s.words.fill(k);
  return s;
}

bool consistent(const Sample& s) {
  for (std::uint64_t w : s.words)
    if (w != s.words[0]) return false;
  return true;
}

RingLayout layout(std::uint32_t slots, std::string type = "Sample", std::uint32_t version = 1) {
  return RingLayout{std::move(type), version, sizeof(Sample), slots};
}

// Unique per test and process (the unit tests may run in parallel).
std::string ring_name(const char* tag) {
  return "/focrt-obs-unittest" + std::to_string(getpid()) + "-" + tag;
}

bool exists(const std::string& name) {
  struct stat st {};
  return ::stat(("/dev/shm" + name).c_str(), &st) == 0;
}

TEST(ObserverRing, ReaderReceivesEverySampleInOrder) {
  const std::string name = ring_name("order");
  auto w = RingWriter::open(name, layout(64));
  ASSERT_TRUE(w) << w.error();
  RingReader r(name, layout(64));
  ASSERT_TRUE(r.refresh()) << r.last_error();
  for (std::uint64_t k = 0; k < 1000; ++k) {
    const Sample s = make(k);
    w.value().write(&s, sizeof s);
    Sample got{};
    ASSERT_TRUE(r.take(&got, sizeof got));
    EXPECT_EQ(got.words[0], k);
    EXPECT_TRUE(consistent(got));
  }
  Sample none = make(7777);
  EXPECT_FALSE(r.take(&none, sizeof none));
  EXPECT_EQ(none.words[0], 7777u) << "a failed take must leave out untouched";
  EXPECT_EQ(r.counters().taken, 1000u);
  EXPECT_EQ(r.counters().lost, 0u);
}

TEST(ObserverRing, ReaderThatFallsBehindCountsExactlyWhatItLost) {
  const std::string name = ring_name("behind");
  auto w = RingWriter::open(name, layout(16));
  ASSERT_TRUE(w) << w.error();
  RingReader r(name, layout(16));
  ASSERT_TRUE(r.refresh());
  for (std::uint64_t k = 0; k < 16 + 9; ++k) {
    const Sample s = make(k);
    w.value().write(&s, sizeof s);
  }
  Sample got{};
  ASSERT_TRUE(r.take(&got, sizeof got));
  EXPECT_EQ(got.words[0], 9u) << "the oldest sample still in the ring";
  EXPECT_EQ(r.counters().lost, 9u);
  std::uint64_t n = 1;
  while (r.take(&got, sizeof got)) ++n;
  EXPECT_EQ(n, 16u);
  EXPECT_EQ(got.words[0], 24u);
}

TEST(ObserverRing, LateReaderStartsAtItsBacklog) {
  const std::string name = ring_name("backlog");
  auto w = RingWriter::open(name, layout(8));
  ASSERT_TRUE(w);
  for (std::uint64_t k = 0; k < 5; ++k) {
    const Sample s = make(k);
    w.value().write(&s, sizeof s);
  }
  RingReader latest(name, layout(8), 1);
  RingReader fresh(name, layout(8), 0);
  ASSERT_TRUE(latest.refresh() && fresh.refresh());
  Sample got{};
  ASSERT_TRUE(latest.take(&got, sizeof got));
  EXPECT_EQ(got.words[0], 4u);
  EXPECT_FALSE(latest.take(&got, sizeof got));
  EXPECT_FALSE(fresh.take(&got, sizeof got));
}

TEST(ObserverRing, RingThatAppearsAfterTheReaderIsReadFromItsFirstSample) {
  const std::string name = ring_name("appears");
  RingReader r(name, layout(8), 0);
  EXPECT_FALSE(r.refresh());
  auto w = RingWriter::open(name, layout(8));
  ASSERT_TRUE(w);
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Sample s = make(k);
    w.value().write(&s, sizeof s);
  }
  ASSERT_TRUE(r.refresh());
  Sample got{};
  for (std::uint64_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(r.take(&got, sizeof got));
    EXPECT_EQ(got.words[0], k);
  }
}

// The seqlock: a writer overwriting a 2-slot ring as fast as it can while a reader copies. Every sample
// the reader accepts is whole; the rest are counted as lost, and taken + lost accounts for every write.
TEST(ObserverRing, ReaderNeverAcceptsATornSample) {
  const std::string name = ring_name("torn");
  auto w = RingWriter::open(name, layout(2));
  ASSERT_TRUE(w);
  RingReader r(name, layout(2));
  ASSERT_TRUE(r.refresh());
  std::atomic<bool> done{false};
  constexpr std::uint64_t kWrites = 200'000;
  std::thread writer([&] {
    for (std::uint64_t k = 0; k < kWrites; ++k) {
      const Sample s = make(k);
      w.value().write(&s, sizeof s);
    }
    done = true;
  });
  std::uint64_t torn = 0, backwards = 0, last = 0;
  bool first = true;
  Sample got{};
  while (!done.load() || r.pending() > 0) {
    if (!r.take(&got, sizeof got)) continue;
    if (!consistent(got)) ++torn;
    if (!first && got.words[0] <= last) ++backwards;
    last = got.words[0];
    first = false;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(r.counters().taken, 0u);
  EXPECT_EQ(r.counters().taken + r.counters().lost, kWrites);
}

// The property the telemetry path needs: readers SIGKILLed at random points, over and over, while the
// writer writes. The writer never waits for anything, and a reader that stays alive still gets every
// sample in order with nothing lost.
TEST(ObserverRing, ReadersKilledAtAnyPointLeaveTheWriterAndOtherReadersUntouched) {
  const std::string name = ring_name("kill");
  auto w = RingWriter::open(name, layout(256));
  ASSERT_TRUE(w);
  RingReader survivor(name, layout(256));
  ASSERT_TRUE(survivor.refresh());
  std::uint64_t next_expected = 0, wrong = 0;
  Sample got{};
  std::uint64_t k = 0;
  for (int kill_round = 0; kill_round < 40; ++kill_round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // A reader that reads and waits in a tight loop until it is killed.
      RingReader victim(name, layout(256));
      Sample s{};
      for (;;) {
        if (!victim.refresh()) continue;
        RingReader* one[] = {&victim};
        if (!victim.take(&s, sizeof s)) (void)RingReader::wait_any(one, 1'000'000);
      }
    }
    // Write while the victim reads, then kill it at an arbitrary point.
    for (int i = 0; i < 200; ++i, ++k) {
      const Sample s = make(k);
      w.value().write(&s, sizeof s);
      if (i % 50 == 49) std::this_thread::sleep_for(std::chrono::microseconds(100 + 37 * kill_round));
      while (survivor.take(&got, sizeof got)) {
        if (got.words[0] != next_expected || !consistent(got)) ++wrong;
        next_expected = got.words[0] + 1;
      }
    }
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
  }
  while (survivor.take(&got, sizeof got)) {
    if (got.words[0] != next_expected || !consistent(got)) ++wrong;
    next_expected = got.words[0] + 1;
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(next_expected, k);
  EXPECT_EQ(survivor.counters().lost, 0u);
  EXPECT_EQ(w.value().written(), k);
}

TEST(ObserverRing, WriterWakesAWaitingReaderAndAnIdleWaitTimesOut) {
  const std::string a = ring_name("wake-a"), b = ring_name("wake-b");
  auto wa = RingWriter::open(a, layout(8));
  auto wb = RingWriter::open(b, layout(8));
  ASSERT_TRUE(wa && wb);
  RingReader ra(a, layout(8)), rb(b, layout(8));
  ASSERT_TRUE(ra.refresh() && rb.refresh());
  RingReader* both[] = {&ra, &rb};

  auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(RingReader::wait_any(both, 30'000'000));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 29ms);

  // A write to the second ring wakes a reader sleeping on both, long before its 5 s timeout.
  std::thread writer([&] {
    std::this_thread::sleep_for(20ms);
    const Sample s = make(1);
    wb.value().write(&s, sizeof s);
  });
  t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(RingReader::wait_any(both, 5'000'000'000));
  const auto waited = std::chrono::steady_clock::now() - t0;
  writer.join();
  EXPECT_GE(waited, 15ms);
  EXPECT_LT(waited, 2s);
  Sample got{};
  EXPECT_FALSE(ra.take(&got, sizeof got));
  EXPECT_TRUE(rb.take(&got, sizeof got));
}

// The writer owes a wake only to a reader that is asleep, and only once per sleep: the split write the
// Publisher uses (commit before its iceoryx publish, wake after). A reader asleep when a sample is
// committed stays asleep until wake().
TEST(ObserverRing, CommitOwesAWakeOnlyToASleepingReaderAndWakeWakesIt) {
  const std::string name = ring_name("owe");
  auto w = RingWriter::open(name, layout(8));
  ASSERT_TRUE(w);
  RingReader r(name, layout(8));
  ASSERT_TRUE(r.refresh());
  const Sample s = make(1);
  EXPECT_FALSE(w.value().commit(&s, sizeof s)) << "nobody sleeps: no wake owed";
  std::atomic<int> wakes{0};
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    RingReader* one[] = {&r};
    Sample got{};
    while (!stop) {
      while (r.take(&got, sizeof got)) {
      }
      (void)RingReader::wait_any(one, 5'000'000'000);
      ++wakes;
    }
  });
  // Commit until one finds the reader asleep (it owes the wake and clears the bit).
  bool owed = false;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (!owed && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(5ms);
    owed = w.value().commit(&s, sizeof s);
  }
  ASSERT_TRUE(owed);
  EXPECT_FALSE(w.value().commit(&s, sizeof s)) << "the commit that saw the bit cleared it";
  const int before = wakes.load();
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(wakes.load(), before) << "without wake() the sleeping reader is not woken";
  stop = true;
  w.value().wake();
  reader.join();
  EXPECT_EQ(wakes.load(), before + 1);
}

TEST(ObserverRing, WaitWithNothingAttachedSleepsTheTimeout) {
  RingReader absent(ring_name("absent"), layout(8));
  EXPECT_FALSE(absent.refresh());
  EXPECT_TRUE(absent.last_error().empty()) << "a ring that does not exist yet is not an error";
  RingReader* one[] = {&absent};
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(RingReader::wait_any(one, 20'000'000));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 19ms);
}

TEST(ObserverRing, SecondLiveWriterIsRefusedWithItsPid) {
  const std::string name = ring_name("two");
  auto w = RingWriter::open(name, layout(8));
  ASSERT_TRUE(w);
  auto again = RingWriter::open(name, layout(8));
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().find("already writes"), std::string::npos) << again.error();
  EXPECT_NE(again.error().find(name), std::string::npos) << again.error();
  // Another process too.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto other = RingWriter::open(name, layout(8));
    _exit(!other && other.error().find(std::to_string(getppid())) != std::string::npos ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

// A writer SIGKILLed (here: _exit without destructors, so the segment keeps its dead writer) is continued
// by the next writer of the same layout: readers keep their cursor and lose nothing.
TEST(ObserverRing, RestartedWriterContinuesTheRingOfADeadOne) {
  const std::string name = ring_name("restart");
  RingReader r(name, layout(64));
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto w = RingWriter::open(name, layout(64));
    if (!w) _exit(2);
    for (std::uint64_t k = 0; k < 10; ++k) {
      const Sample s = make(k);
      w.value().write(&s, sizeof s);
    }
    _exit(0);  // no destructor: like a kill, the segment stays with a dead writer pid
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  r = RingReader(name, layout(64), 64);
  ASSERT_TRUE(r.refresh());
  EXPECT_FALSE(r.writer_alive());
  auto w = RingWriter::open(name, layout(64));
  ASSERT_TRUE(w) << w.error();
  EXPECT_TRUE(r.writer_alive());
  EXPECT_EQ(w.value().written(), 10u);
  for (std::uint64_t k = 10; k < 20; ++k) {
    const Sample s = make(k);
    w.value().write(&s, sizeof s);
  }
  Sample got{};
  for (std::uint64_t k = 0; k < 20; ++k) {
    ASSERT_TRUE(r.take(&got, sizeof got));
    EXPECT_EQ(got.words[0], k);
  }
  EXPECT_EQ(r.counters().lost, 0u);
  EXPECT_EQ(r.counters().reattached, 0u);
}

// A writer that exits cleanly unlinks its ring; the next writer creates a new one and an attached reader
// moves over to it after draining the old one.
TEST(ObserverRing, CleanExitUnlinksAndReaderFollowsTheNextWriter) {
  const std::string name = ring_name("clean");
  RingReader r(name, layout(16));
  {
    auto w = RingWriter::open(name, layout(16));
    ASSERT_TRUE(w);
    ASSERT_TRUE(r.refresh());
    const Sample s = make(100);
    w.value().write(&s, sizeof s);
  }
  EXPECT_FALSE(exists(name));
  auto w2 = RingWriter::open(name, layout(16));
  ASSERT_TRUE(w2);
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Sample s = make(200 + k);
    w2.value().write(&s, sizeof s);
  }
  Sample got{};
  EXPECT_TRUE(r.refresh());
  ASSERT_TRUE(r.take(&got, sizeof got));
  EXPECT_EQ(got.words[0], 100u) << "the old ring is drained first";
  EXPECT_FALSE(r.take(&got, sizeof got));
  EXPECT_TRUE(r.refresh());
  for (std::uint64_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(r.take(&got, sizeof got));
    EXPECT_EQ(got.words[0], 200 + k);
  }
  EXPECT_EQ(r.counters().reattached, 1u);
}

TEST(ObserverRing, ReaderRefusesAnotherLayoutAndSaysWhatItFound) {
  const std::string name = ring_name("layout");
  auto w = RingWriter::open(name, layout(8, "Sample", 3));
  ASSERT_TRUE(w);
  RingReader r(name, layout(8, "Sample", 4));
  EXPECT_FALSE(r.refresh());
  EXPECT_NE(r.last_error().find("Sample v3"), std::string::npos) << r.last_error();
  EXPECT_NE(r.last_error().find("expected Sample v4"), std::string::npos) << r.last_error();
  EXPECT_EQ(r.counters().layout_mismatches, 1u);
  EXPECT_FALSE(r.refresh());
  EXPECT_EQ(r.counters().layout_mismatches, 1u) << "the same problem is counted once";
}

TEST(ObserverRing, WriterReplacesADeadWritersSegmentOfAnotherLayout) {
  const std::string name = ring_name("replace");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto old = RingWriter::open(name, layout(8, "Sample", 1));
    _exit(old ? 0 : 2);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(exists(name));
  auto w = RingWriter::open(name, layout(32, "Sample", 2));
  ASSERT_TRUE(w) << w.error();
  RingReader r(name, layout(32, "Sample", 2));
  EXPECT_TRUE(r.refresh()) << r.last_error();
}

TEST(ObserverRing, StaleCleanUpRemovesOnlyRingsWithoutALiveWriter) {
  const std::string robot = "unittest" + std::to_string(getpid()) + "stale";
  const std::string dead = focrt::ipc::observer_ring_name(robot, "Dead");
  const std::string live = focrt::ipc::observer_ring_name(robot, "Live");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto w = RingWriter::open(dead, layout(8));
    _exit(w ? 0 : 2);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  auto w = RingWriter::open(live, layout(8));
  ASSERT_TRUE(w);
  EXPECT_EQ(focrt::ipc::remove_stale_observer_rings(robot), 1);
  EXPECT_FALSE(exists(dead));
  EXPECT_TRUE(exists(live));
}

TEST(ObserverRing, WriteAllocatesNothing) {
  const std::string name = ring_name("alloc");
  auto w = RingWriter::open(name, layout(16));
  ASSERT_TRUE(w);
  RingReader r(name, layout(16));
  ASSERT_TRUE(r.refresh());
  const Sample s = make(3);
  focrt::rt::AllocationGuard guard;
  for (int i = 0; i < 1000; ++i) w.value().write(&s, sizeof s);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(ObserverRing, BadSlotCountIsRefused) {
  auto w = RingWriter::open(ring_name("bad"), layout(12));
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().find("power of two"), std::string::npos) << w.error();
}

}  // namespace
