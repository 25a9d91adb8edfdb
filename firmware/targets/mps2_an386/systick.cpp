// SysTick with a wrap counter: the 24-bit down-counter reloads at 2^24 and the interrupt counts wraps,
// so systick_now() is monotonic across wraps. The interrupt fires every 0.67 s of virtual time.
#include "focrt/m4/systick.hpp"

#include <cstdint>

namespace {
volatile uint32_t& reg(uintptr_t address) { return *reinterpret_cast<volatile uint32_t*>(address); }
constexpr uintptr_t kSystCsr = 0xE000E010;
constexpr uintptr_t kSystRvr = 0xE000E014;
constexpr uintptr_t kSystCvr = 0xE000E018;
constexpr uint32_t kReload = 0x00FFFFFF;
constexpr uintptr_t kIcsr = 0xE000ED04;
constexpr uint32_t kPendStSet = 1u << 26;
volatile uint32_t g_wraps = 0;
}  // namespace

extern "C" void systick_handler() { g_wraps = g_wraps + 1; }

namespace focrt::m4 {

void systick_start() {
  reg(kSystRvr) = kReload;
  reg(kSystCvr) = 0;
  g_wraps = 0;
  reg(kSystCsr) = 0x7;  // enable, tick interrupt, processor clock
  // The counter starts at 0 and reloads on the first tick without an interrupt: wait for that reload so
  // the count starts at 0 ticks with no wrap to account for.
  while (reg(kSystCvr) == 0) {
  }
}

uint32_t systick_now() {
  // QEMU takes interrupts only between translation blocks, so a wrap can be visible in the counter
  // while its interrupt is still pending: count it from the pending bit when the counter has just
  // reloaded (upper half of its range).
  uint32_t wraps = 0;
  uint32_t count = 0;
  bool pending = false;
  do {
    wraps = g_wraps;
    count = reg(kSystCvr);
    pending = (reg(kIcsr) & kPendStSet) != 0;
  } while (wraps != g_wraps);
  if (pending && count > kReload / 2) {
    ++wraps;
  }
  return wraps * (kReload + 1) + (kReload - count);
}

}  // namespace focrt::m4
