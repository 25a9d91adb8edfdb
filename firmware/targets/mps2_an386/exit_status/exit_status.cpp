// Proves a failing image fails: main's status must come back as QEMU's exit status (CTest expects 5).
#include "focrt/m4/semihosting.hpp"

int main() {
  focrt::m4::sh_write("m4 exit status: returning 5 on purpose\n");
  return 5;
}
