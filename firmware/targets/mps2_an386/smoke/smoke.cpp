// Smoke image: proves the runtime (vector table, FPU enable, .data/.bss, static constructors,
// semihosting text and exit status, SysTick) works before any firmware runs on it.
#include <cmath>
#include <cstdint>

#include "focrt/m4/semihosting.hpp"
#include "focrt/m4/systick.hpp"

namespace {
int g_initialised = 7;  // .data
int g_zeroed;           // .bss
struct Constructed {
  Constructed() : value(42) {}
  int value;
};
Constructed g_constructed;
}  // namespace

int main() {
  using namespace focrt::m4;
  int failures = 0;
  if (g_initialised != 7 || g_zeroed != 0 || g_constructed.value != 42) {
    sh_write("FAIL: .data/.bss/constructors not set up\n");
    ++failures;
  }
  volatile float x = 2.0f;
  float root = std::sqrt(x);  // single-precision FPU instruction
  if (std::fabs(root * root - 2.0f) > 1e-6f) {
    sh_write("FAIL: FPU sqrt\n");
    ++failures;
  }
  systick_start();
  uint32_t t0 = systick_now();
  volatile uint32_t sink = 0;
  for (uint32_t i = 0; i < 100000; ++i) sink = sink + i;
  uint32_t ticks = systick_now() - t0;
  if (ticks == 0) {
    sh_write("FAIL: SysTick does not advance\n");
    ++failures;
  }
  sh_write("m4 smoke: sqrt(2)=");
  sh_write_float(root, 6);
  sh_write(" loop ticks=");
  sh_write_uint(ticks);
  sh_write(failures == 0 ? " PASS\n" : " FAIL\n");
  return failures;
}
