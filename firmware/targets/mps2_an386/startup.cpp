// Reset and exception entry for the mps2-an386 images: vector table, .data/.bss set-up, FPU enable,
// C++ static constructors, then main(); main's return value becomes QEMU's exit status. Faults print a
// line and exit non-zero so a crash can never look like a pass. No heap: _sbrk refuses every request.
#include <cstddef>
#include <cstdint>

#include "focrt/m4/semihosting.hpp"

extern "C" {
extern uint32_t __data_load;
extern uint32_t __data_start;
extern uint32_t __data_end;
extern uint32_t __bss_start;
extern uint32_t __bss_end;
extern uint32_t __stack_top;
using InitFn = void (*)();
extern InitFn __preinit_array_start[];
extern InitFn __preinit_array_end[];
extern InitFn __init_array_start[];
extern InitFn __init_array_end[];

int focrt_call_main();  // call_main.c: C may call main(), C++ may not
[[noreturn]] void reset_handler();
void systick_handler();
}

namespace {

volatile uint32_t& reg(uintptr_t address) { return *reinterpret_cast<volatile uint32_t*>(address); }

constexpr uintptr_t kCpacr = 0xE000ED88;
constexpr uintptr_t kCfsr = 0xE000ED28;
constexpr uintptr_t kHfsr = 0xE000ED2C;

[[noreturn]] void fault_exit(const char* what) {
  focrt::m4::sh_write("\n*** ");
  focrt::m4::sh_write(what);
  focrt::m4::sh_write(" CFSR=0x");
  uint32_t cfsr = reg(kCfsr);
  uint32_t hfsr = reg(kHfsr);
  char hex[9];
  for (int i = 7; i >= 0; --i) {
    hex[7 - i] = "0123456789abcdef"[(cfsr >> (4 * i)) & 0xF];
  }
  hex[8] = 0;
  focrt::m4::sh_write(hex);
  focrt::m4::sh_write(" HFSR=0x");
  for (int i = 7; i >= 0; --i) {
    hex[7 - i] = "0123456789abcdef"[(hfsr >> (4 * i)) & 0xF];
  }
  focrt::m4::sh_write(hex);
  focrt::m4::sh_write("\n");
  focrt::m4::sh_exit(3);
}

}  // namespace

extern "C" void nmi_handler() { fault_exit("NMI"); }
extern "C" void hard_fault_handler() { fault_exit("HardFault"); }
extern "C" void mem_manage_handler() { fault_exit("MemManage fault"); }
extern "C" void bus_fault_handler() { fault_exit("BusFault"); }
extern "C" void usage_fault_handler() { fault_exit("UsageFault"); }
extern "C" void default_handler() { fault_exit("unexpected interrupt"); }

extern "C" [[noreturn]] void reset_handler() {
  // The FPU must be on before the first floating-point instruction (CP10/CP11 full access).
  reg(kCpacr) = reg(kCpacr) | (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");

  const uint32_t* src = &__data_load;
  for (uint32_t* dst = &__data_start; dst < &__data_end;) {
    *dst++ = *src++;
  }
  for (uint32_t* dst = &__bss_start; dst < &__bss_end;) {
    *dst++ = 0;
  }
  for (InitFn* fn = __preinit_array_start; fn < __preinit_array_end; ++fn) {
    (*fn)();
  }
  for (InitFn* fn = __init_array_start; fn < __init_array_end; ++fn) {
    (*fn)();
  }
  focrt::m4::sh_exit(focrt_call_main());
}

// No heap on the MCU: anything that reaches sbrk (malloc, new, newlib stdio) is a bug and ends the image.
extern "C" void* _sbrk(ptrdiff_t) {
  focrt::m4::sh_write("\n*** heap allocation attempted (no heap on the MCU)\n");
  focrt::m4::sh_exit(4);
}

// Cortex-M4 vector table: 16 system entries; the MPS2 peripherals' IRQs are unused.
using Vector = void (*)();
extern "C" __attribute__((section(".isr_vector"), used)) const Vector g_vector_table[16] = {
    reinterpret_cast<Vector>(&__stack_top),
    reset_handler,
    nmi_handler,
    hard_fault_handler,
    mem_manage_handler,
    bus_fault_handler,
    usage_fault_handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    default_handler,  // SVCall
    default_handler,  // DebugMonitor
    nullptr,
    default_handler,  // PendSV
    systick_handler,
};
