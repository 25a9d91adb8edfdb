// SysTick as a monotonic tick counter for measurements on the emulated Cortex-M4F.
// On mps2-an386 SysTick runs from the 25 MHz processor clock; under `qemu-system-arm -icount shift=0`
// one instruction takes 1 ns of virtual time, so one tick = 40 instructions. Measure long runs and
// divide: a single short interval is quantised to 40 instructions.
#pragma once

#include <cstdint>

namespace focrt::m4 {

inline constexpr uint32_t kSystickHz = 25'000'000;
inline constexpr uint32_t kInstructionsPerTickIcount0 = 40;

void systick_start();
// Monotonic ticks since systick_start(); wraps after 2^32 ticks (172 s at 25 MHz).
uint32_t systick_now();

}  // namespace focrt::m4
