#include "focrt/can/sim_bus.hpp"

#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "bus_contract.hpp"
#include "focrt/can/bit_timing.hpp"

namespace focrt::can::test {
namespace {

using namespace std::chrono_literals;

std::string unique_name(const char* tag) {
  static std::atomic<int> counter{0};
  return std::string(tag) + "-" + std::to_string(getpid()) + "-" + std::to_string(counter.fetch_add(1));
}

class SimBusBackend final : public BusBackend {
 public:
  const char* name() const override { return "SimBus"; }
  void set_up() override {
    name_ = unique_name("contract");
    auto r = SimBus::create(name_);
    ASSERT_NE(r.bus, nullptr) << r.error;
    creator_ = std::move(r.bus);
  }
  void tear_down() override { creator_.reset(); }
  std::unique_ptr<Bus> endpoint() override {
    auto r = SimBus::open(name_);
    EXPECT_NE(r.bus, nullptr) << r.error;
    return std::move(r.bus);
  }

 private:
  std::string name_;
  std::unique_ptr<SimBus> creator_;
};

SimBusBackend g_backend;
INSTANTIATE_TEST_SUITE_P(SimBus, BusContract, ::testing::Values(&g_backend),
                         [](const auto&) { return std::string("SimBus"); });

Frame numbered(std::uint32_t id, std::uint32_t n) {
  Frame f;
  f.id = id;
  f.len = 4;
  for (int i = 0; i < 4; ++i) f.data[i] = static_cast<std::uint8_t>(n >> (8 * i));
  return f;
}

std::uint32_t number_of(const Frame& f) {
  return static_cast<std::uint32_t>(f.data[0]) | (static_cast<std::uint32_t>(f.data[1]) << 8) |
         (static_cast<std::uint32_t>(f.data[2]) << 16) | (static_cast<std::uint32_t>(f.data[3]) << 24);
}

std::int64_t now_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Bus2 {
  std::unique_ptr<SimBus> a;
  std::unique_ptr<SimBus> b;
};

Bus2 make_pair(const SimBusConfig& config) {
  const std::string name = unique_name("pair");
  auto a = SimBus::create(name, config);
  EXPECT_NE(a.bus, nullptr) << a.error;
  auto b = SimBus::open(name);
  EXPECT_NE(b.bus, nullptr) << b.error;
  return {std::move(a.bus), std::move(b.bus)};
}

TEST(SimBus, OverflowIsCountedExactlyWhenAReaderFallsBehind) {
  SimBusConfig config;
  config.slot_count = 16;
  auto [tx, rx] = make_pair(config);
  constexpr std::uint32_t kSent = 16 + 5;
  for (std::uint32_t i = 0; i < kSent; ++i) ASSERT_EQ(tx->send(numbered(0x100, i)), Status::kOk);
  std::vector<std::uint32_t> got;
  Received r;
  while (rx->receive(r, 0ms) == Status::kOk) got.push_back(number_of(r.frame));
  EXPECT_EQ(rx->counters().rx_overflow, 5U);
  ASSERT_EQ(got.size(), 16U);
  for (std::uint32_t i = 0; i < 16; ++i) EXPECT_EQ(got[i], 5 + i);  // the newest ring's worth, in order
}

TEST(SimBus, ReaderWithinTheRingLosesNothing) {
  SimBusConfig config;
  config.slot_count = 16;
  auto [tx, rx] = make_pair(config);
  for (std::uint32_t i = 0; i < 16; ++i) ASSERT_EQ(tx->send(numbered(0x100, i)), Status::kOk);
  Received r;
  int n = 0;
  while (rx->receive(r, 0ms) == Status::kOk) ++n;
  EXPECT_EQ(n, 16);
  EXPECT_EQ(rx->counters().rx_overflow, 0U);
}

TEST(SimBus, BlockedReceiveSleepsInsteadOfPolling) {
  auto [tx, rx] = make_pair({});
  Received r;
  const std::int64_t wall0 = now_ns(CLOCK_MONOTONIC);
  const std::int64_t cpu0 = now_ns(CLOCK_THREAD_CPUTIME_ID);
  EXPECT_EQ(rx->receive(r, 200ms), Status::kTimeout);
  const std::int64_t wall = now_ns(CLOCK_MONOTONIC) - wall0;
  const std::int64_t cpu = now_ns(CLOCK_THREAD_CPUTIME_ID) - cpu0;
  EXPECT_GE(wall, 200'000'000);
  // A polling loop would burn the whole 200 ms; a futex wait costs microseconds.
  EXPECT_LT(cpu, 20'000'000);
}

TEST(SimBus, BlockedReceiveWakesWhenAFrameIsPublished) {
  auto [tx, rx] = make_pair({});
  std::thread sender([&] {
    std::this_thread::sleep_for(50ms);
    EXPECT_EQ(tx->send(numbered(0x7, 42)), Status::kOk);
  });
  Received r;
  const std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
  ASSERT_EQ(rx->receive(r, 5s), Status::kOk);
  const std::int64_t waited = now_ns(CLOCK_MONOTONIC) - t0;
  sender.join();
  EXPECT_EQ(number_of(r.frame), 42U);
  EXPECT_LT(waited, 2'000'000'000);  // woken by the publish, not by the 5 s timeout
}

TEST(SimBus, ManyProducersDeliverEveryFrameOnceInPerProducerOrder) {
  SimBusConfig config;
  config.slot_count = 1 << 16;  // larger than all frames: no overflow allowed
  // On a loaded machine a producer can be preempted between claim and commit for tens of ms; this test is
  // about delivery, so the crashed-producer bound must not fire.
  config.stale_commit_ns = 5'000'000'000;
  const std::string name = unique_name("stress");
  auto creator = SimBus::create(name, config);
  ASSERT_NE(creator.bus, nullptr) << creator.error;
  constexpr int kProducers = 4;
  constexpr int kReceivers = 2;
  constexpr std::uint32_t kPerProducer = 5000;
  std::vector<std::unique_ptr<SimBus>> rx;
  for (int i = 0; i < kReceivers; ++i) rx.push_back(std::move(SimBus::open(name).bus));
  std::vector<std::unique_ptr<SimBus>> tx;
  for (int i = 0; i < kProducers; ++i) tx.push_back(std::move(SimBus::open(name).bus));

  std::vector<std::vector<std::uint32_t>> got(kReceivers * kProducers);
  std::vector<std::thread> threads;
  for (int i = 0; i < kReceivers; ++i) {
    threads.emplace_back([&, i] {
      Received r;
      for (std::uint32_t n = 0; n < kProducers * kPerProducer; ++n) {
        if (rx[i]->receive(r, 10s) != Status::kOk) return;
        got[i * kProducers + r.frame.id].push_back(number_of(r.frame));
      }
    });
  }
  for (int p = 0; p < kProducers; ++p) {
    threads.emplace_back([&, p] {
      for (std::uint32_t n = 0; n < kPerProducer; ++n) {
        ASSERT_EQ(tx[p]->send(numbered(static_cast<std::uint32_t>(p), n)), Status::kOk);
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kReceivers; ++i) {
    EXPECT_EQ(rx[i]->counters().rx_overflow, 0U);
    EXPECT_EQ(rx[i]->counters().rx_stale_skipped, 0U);
    for (int p = 0; p < kProducers; ++p) {
      const auto& seq = got[i * kProducers + p];
      ASSERT_EQ(seq.size(), kPerProducer) << "receiver " << i << " producer " << p;
      for (std::uint32_t n = 0; n < kPerProducer; ++n) ASSERT_EQ(seq[n], n);
    }
  }
}

TEST(SimBus, ReaderSkipsAndCountsASlotWhoseProducerNeverCommitted) {
  SimBusConfig config;
  config.stale_commit_ns = 20'000'000;
  auto [tx, rx] = make_pair(config);
  ASSERT_EQ(tx->send(numbered(0x1, 1)), Status::kOk);
  tx->abandon_claim_for_test();  // a producer killed between claim and commit
  ASSERT_EQ(tx->send(numbered(0x1, 3)), Status::kOk);
  Received r;
  ASSERT_EQ(rx->receive(r, 1s), Status::kOk);
  EXPECT_EQ(number_of(r.frame), 1U);
  const std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
  ASSERT_EQ(rx->receive(r, 1s), Status::kOk);
  const std::int64_t waited = now_ns(CLOCK_MONOTONIC) - t0;
  EXPECT_EQ(number_of(r.frame), 3U);
  EXPECT_EQ(rx->counters().rx_stale_skipped, 1U);
  EXPECT_GE(waited, 20'000'000);  // it waited out the bound before giving up on the slot
}

TEST(SimBus, WriterReclaimsASlotAbandonedByACrashedProducer) {
  SimBusConfig config;
  config.slot_count = 4;
  config.stale_commit_ns = 10'000'000;
  auto [tx, rx] = make_pair(config);
  tx->abandon_claim_for_test();  // seq 0 never written
  // seq 1..3 fill the ring; seq 4 lands on slot 0 whose previous owner (seq 0) never committed.
  for (std::uint32_t i = 1; i <= 4; ++i) ASSERT_EQ(tx->send(numbered(0x1, i)), Status::kOk);
  EXPECT_EQ(tx->stats().reclaimed_slots, 1U);
}

TEST(SimBus, StalledProducerWhoseSlotWasReclaimedGetsLostSlotAndEveryFrameIsAccountedFor) {
  SimBusConfig config;
  config.slot_count = 4;
  config.stale_commit_ns = 5'000'000;
  auto [tx, rx] = make_pair(config);
  const std::uint64_t stalled = tx->claim_for_test();  // seq 0: claimed, then the producer stalls
  for (std::uint32_t i = 1; i <= 4; ++i)
    ASSERT_EQ(tx->send(numbered(0x1, i)), Status::kOk);  // seq 4 reclaims
  EXPECT_EQ(tx->stats().reclaimed_slots, 1U);
  EXPECT_EQ(tx->publish_claimed_for_test(stalled, numbered(0x1, 0)), Status::kLostSlot);
  EXPECT_EQ(tx->counters().tx_dropped, 1U);
  std::vector<std::uint32_t> got;
  Received r;
  while (rx->receive(r, 0ms) == Status::kOk) got.push_back(number_of(r.frame));
  EXPECT_EQ(got, (std::vector<std::uint32_t>{1, 2, 3, 4}));
  const BusCounters c = rx->counters();
  EXPECT_EQ(c.rx_overflow + c.rx_stale_skipped, 1U);  // seq 0 is accounted for, not silently missing
}

TEST(SimBus, FdFrameOnClassicBusIsRefused) {
  SimBusConfig config;
  config.fd = false;
  auto [tx, rx] = make_pair(config);
  Frame f;
  f.fd = true;
  f.len = 12;
  EXPECT_FALSE(tx->fd_enabled());
  EXPECT_EQ(tx->send(f), Status::kFdDisabled);
}

TEST(SimBus, ArrivalTimesSerialiseBackToBackFramesAtTheBitRate) {
  auto [tx, rx] = make_pair({});
  Frame f;
  f.id = 0x123;
  f.fd = true;
  f.brs = true;
  f.len = 64;
  ASSERT_EQ(tx->send(f), Status::kOk);
  ASSERT_EQ(tx->send(f), Status::kOk);
  Received r1;
  Received r2;
  ASSERT_EQ(rx->receive(r1, 1s), Status::kOk);
  ASSERT_EQ(rx->receive(r2, 1s), Status::kOk);
  // Sent back to back (well within one frame time): the second can arrive one whole frame later at best.
  EXPECT_EQ(r2.bus_arrival_ns - r1.bus_arrival_ns, frame_duration_ns(f, BitTiming{}));
  EXPECT_GT(tx->stats().busy_ns, 0);
}

TEST(SimBus, CreatorUnlinksTheSegment) {
  const std::string name = unique_name("unlink");
  {
    auto bus = SimBus::create(name);
    ASSERT_NE(bus.bus, nullptr);
    EXPECT_NE(SimBus::open(name).bus, nullptr);
  }
  EXPECT_EQ(SimBus::open(name).bus, nullptr);
}

TEST(SimBus, CreatingAnExistingBusFailsWithAHint) {
  const std::string name = unique_name("dup");
  auto first = SimBus::create(name);
  ASSERT_NE(first.bus, nullptr);
  auto second = SimBus::create(name);
  EXPECT_EQ(second.bus, nullptr);
  EXPECT_NE(second.error.find("remove_stale_segments"), std::string::npos) << second.error;
}

TEST(SimBus, OpeningAMissingBusSaysSo) {
  auto r = SimBus::open(unique_name("missing"));
  EXPECT_EQ(r.bus, nullptr);
  EXPECT_NE(r.error.find("not found"), std::string::npos) << r.error;
}

TEST(SimBus, RejectsSlotCountThatIsNotAPowerOfTwo) {
  SimBusConfig config;
  config.slot_count = 100;
  EXPECT_EQ(SimBus::create(unique_name("pow2"), config).bus, nullptr);
}

}  // namespace
}  // namespace focrt::can::test
