// AllocationGuard: counts heap allocations made while it is alive, so a test can prove that an RT loop
// allocates nothing after activation:
//
//   rt::AllocationGuard guard;   // after set-up
//   for (...) loop_body();
//   EXPECT_EQ(guard.allocations(), 0u);
//
// Lives in the separate library focrt_alloc_guard (link it only into tests and benchmarks): the library
// replaces malloc/calloc/realloc/free/memalign/posix_memalign/aligned_alloc with counting forwards to glibc's
// __libc_* allocator (operator new reaches them through malloc, so C++ allocations are counted too). Under
// AddressSanitizer, which owns the allocator, it counts through __sanitizer_install_malloc_and_free_hooks
// instead. allocations() counts the constructing thread's allocations; process_allocations() counts every
// thread's (iceoryx and gtest have helper threads, so prefer the per-thread figure for a loop).
#pragma once

#include <cstdint>

namespace focrt::rt {

class AllocationGuard {
 public:
  AllocationGuard() noexcept;
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;

  // Allocations (malloc family, operator new) by the thread that constructed the guard since construction.
  std::uint64_t allocations() const noexcept;
  std::uint64_t frees() const noexcept;
  // Allocations by all threads since construction.
  std::uint64_t process_allocations() const noexcept;

  // Total counters since process start.
  static std::uint64_t thread_allocation_count() noexcept;
  static std::uint64_t process_allocation_count() noexcept;

 private:
  std::uint64_t thread_start_;
  std::uint64_t thread_frees_start_;
  std::uint64_t process_start_;
};

}  // namespace focrt::rt
