// Arm semihosting calls (bkpt 0xAB on M-profile): SYS_WRITE0 for text, SYS_EXIT_EXTENDED for a status.
#include "focrt/m4/semihosting.hpp"

#include <cmath>
#include <cstdint>

namespace focrt::m4 {
namespace {

constexpr uint32_t kSysWrite0 = 0x04;
constexpr uint32_t kSysExitExtended = 0x20;
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;

uint32_t semihost(uint32_t op, const void* arg) {
  register uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void sh_write(const char* text) { semihost(kSysWrite0, text); }

void sh_write_uint(unsigned long value) {
  char buffer[24];
  int i = sizeof(buffer) - 1;
  buffer[i] = 0;
  do {
    buffer[--i] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0 && i > 0);
  sh_write(&buffer[i]);
}

void sh_write_int(long value) {
  if (value < 0) {
    sh_write("-");
    sh_write_uint(static_cast<unsigned long>(-(value + 1)) + 1);
  } else {
    sh_write_uint(static_cast<unsigned long>(value));
  }
}

void sh_write_float(float value, int decimals) {
  if (std::isnan(value)) {
    sh_write("nan");
    return;
  }
  if (std::isinf(value)) {
    sh_write(value > 0.0f ? "inf" : "-inf");
    return;
  }
  if (decimals < 0) decimals = 0;
  if (decimals > 9) decimals = 9;
  if (value < 0.0f) {
    sh_write("-");
    value = -value;
  }
  unsigned long scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10;
  // Split in integer and fraction parts before scaling so large values keep their integer digits.
  float integer_part = std::floor(value);
  float fraction = value - integer_part;
  unsigned long whole = static_cast<unsigned long>(integer_part);
  unsigned long frac = static_cast<unsigned long>(std::lround(fraction * static_cast<float>(scale)));
  if (frac >= scale) {
    frac -= scale;
    ++whole;
  }
  sh_write_uint(whole);
  if (decimals > 0) {
    char digits[12];
    for (int i = decimals - 1; i >= 0; --i) {
      digits[i] = static_cast<char>('0' + frac % 10);
      frac /= 10;
    }
    digits[decimals] = 0;
    sh_write(".");
    sh_write(digits);
  }
}

[[noreturn]] void sh_exit(int status) {
  const uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<uint32_t>(status)};
  semihost(kSysExitExtended, block);
  for (;;) {
  }
}

}  // namespace focrt::m4
