#include "focrt/rt/alloc_guard.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "focrt/rt/latency_histogram.hpp"

namespace focrt::rt {
namespace {

// Keeps the optimiser from removing an allocation whose result is otherwise unused.
template <class T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

TEST(AllocationGuard, DetectsOperatorNew) {
  AllocationGuard guard;
  auto* p = new int(42);
  escape(p);
  delete p;
  EXPECT_EQ(guard.allocations(), 1u);
  EXPECT_EQ(guard.frees(), 1u);
}

TEST(AllocationGuard, DetectsMalloc) {
  AllocationGuard guard;
  void* p = std::malloc(64);
  escape(p);
  std::free(p);
  EXPECT_EQ(guard.allocations(), 1u);
}

TEST(AllocationGuard, DetectsAVectorGrowingInALoop) {
  std::vector<int> v;
  AllocationGuard guard;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  EXPECT_GT(guard.allocations(), 0u);
}

TEST(AllocationGuard, ReportsZeroForACleanLoop) {
  LatencyHistogram h;
  std::vector<int> v;
  v.reserve(1000);
  AllocationGuard guard;
  for (int i = 0; i < 1000; ++i) {
    v.push_back(i);
    h.record(i * 1000);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(AllocationGuard, CountsOnlyTheGuardingThreadButSeesOtherThreadsInProcessCount) {
  AllocationGuard guard;
  std::thread t([] {
    auto p = std::make_unique<std::string>(100, 'x');
    escape(p.get());
  });
  t.join();  // std::thread's own state is allocated by this thread
  const std::uint64_t mine = guard.allocations();
  EXPECT_GE(guard.process_allocations(), mine + 1);
}

}  // namespace
}  // namespace focrt::rt
