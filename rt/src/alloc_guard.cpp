// Counting allocator hooks behind AllocationGuard (see the header). Every function here may run inside
// malloc, so none of them may allocate, lock or touch anything that is not trivially initialised.
#include "focrt/rt/alloc_guard.hpp"

#include <atomic>
#include <cstddef>

namespace {
constinit thread_local std::uint64_t t_allocations = 0;
constinit thread_local std::uint64_t t_frees = 0;
constinit std::atomic<std::uint64_t> g_allocations{0};

inline void count_allocation() noexcept {
  ++t_allocations;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
inline void count_free() noexcept {
  ++t_frees;
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)

// Public sanitizer runtime interface (declared in <sanitizer/allocator_interface.h>, which g++ 12 does not
// ship).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t) {
  count_allocation();
}
void on_free(const volatile void*) {
  count_free();
}
__attribute__((constructor)) void install_hooks() {
  __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}
}  // namespace

#else

#include <cerrno>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count_allocation();
  return __libc_realloc(p, size);
}
void free(void* p) {
  if (p != nullptr) count_free();
  __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  count_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"

#endif

namespace focrt::rt {

AllocationGuard::AllocationGuard() noexcept
    : thread_start_(t_allocations),
      thread_frees_start_(t_frees),
      process_start_(g_allocations.load(std::memory_order_relaxed)) {}

std::uint64_t AllocationGuard::allocations() const noexcept {
  return t_allocations - thread_start_;
}
std::uint64_t AllocationGuard::frees() const noexcept {
  return t_frees - thread_frees_start_;
}
std::uint64_t AllocationGuard::process_allocations() const noexcept {
  return g_allocations.load(std::memory_order_relaxed) - process_start_;
}
std::uint64_t AllocationGuard::thread_allocation_count() noexcept {
  return t_allocations;
}
std::uint64_t AllocationGuard::process_allocation_count() noexcept {
  return g_allocations.load(std::memory_order_relaxed);
}

}  // namespace focrt::rt
