// Cortex-M4F self-test: runs the shared scenario (selftest_scenario.hpp) with float32 servo and plant,
// prints every figure over semihosting as "FIG name value", the average instructions per ISR step measured
// with SysTick (valid under qemu -icount shift=0: 40 instructions per tick), and exits with the number of
// failed checks. Nothing here is timed except the servo's isr_step().
#include <cstdint>

#include "focrt/fw/sil/selftest_scenario.hpp"
#include "focrt/m4/semihosting.hpp"
#include "focrt/m4/systick.hpp"

namespace {

struct SystickTimer {
  std::uint32_t t0 = 0;
  std::uint64_t total_ticks = 0;
  std::uint32_t steps = 0;
  void begin() { t0 = focrt::m4::systick_now(); }
  void end() {
    total_ticks += focrt::m4::systick_now() - t0;
    ++steps;
  }
};

// Measures the cost of the timer bracket itself, to subtract it.
std::uint32_t empty_bracket_ticks_x1000() {
  SystickTimer t;
  for (int i = 0; i < 1000; ++i) {
    t.begin();
    t.end();
  }
  return static_cast<std::uint32_t>(t.total_ticks);
}

}  // namespace

int main() {
  using namespace focrt::m4;
  systick_start();
  sh_write("fw_selftest: firmware servo + float32 plant on Cortex-M4F\n");
  SystickTimer timer;
  const auto result = focrt::fw::sil::run_selftest<float>(
      [](const char* name, float v) {
        sh_write("FIG ");
        sh_write(name);
        sh_write(" ");
        sh_write_float(v, 6);
        sh_write("\n");
      },
      timer);
  const std::uint32_t overhead_x1000 = empty_bracket_ticks_x1000();
  // instructions/step = 40 · (ticks/steps − overhead/1000), in integer arithmetic (x1000).
  const std::uint64_t ticks_x1000 = timer.total_ticks * 1000u / timer.steps;
  const std::uint64_t net_x1000 = ticks_x1000 > overhead_x1000 ? ticks_x1000 - overhead_x1000 : 0;
  sh_write("ISR steps ");
  sh_write_uint(timer.steps);
  sh_write(" instructions_per_isr_step ");
  sh_write_uint(static_cast<unsigned long>(net_x1000 * kInstructionsPerTickIcount0 / 1000u));
  sh_write("\n");
  sh_write("servo_ram_bytes ");
  sh_write_uint(sizeof(focrt::fw::sil::SilController<float>::ServoType));
  sh_write("\n");
  sh_write(result.failures == 0 ? "fw_selftest PASS\n" : "fw_selftest FAIL\n");
  return result.failures;
}
