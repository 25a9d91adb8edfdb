// Semihosting output and exit status for Cortex-M images run under qemu-system-arm
// (`-semihosting-config enable=on,target=native`). This is the images' only I/O: text goes to QEMU's
// stdout, and sh_exit() makes QEMU exit with the given status so CTest sees pass/fail.
// Never call these from a timed ISR measurement: a semihosting trap costs thousands of instructions.
#pragma once

#include <cstdint>

namespace focrt::m4 {

void sh_write(const char* text);
void sh_write_int(long value);
void sh_write_uint(unsigned long value);
// Fixed-point rendering of a float, `decimals` digits after the point (0..9); NaN and inf are printed as such.
void sh_write_float(float value, int decimals);
[[noreturn]] void sh_exit(int status);

}  // namespace focrt::m4
