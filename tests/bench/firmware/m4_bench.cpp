// Cortex-M4F figures for ./dev bench: runs the firmware self-test image under
//   qemu-system-arm -machine mps2-an386 -icount shift=0
// (one instruction = 1 ns of virtual time; SysTick at 25 MHz = 40 instructions per tick) and prints the
// image's measured average instructions per servo ISR step, then the image's section sizes and the share of
// text that is the firmware proper (servo, FOC, control) rather than the plant model and the runtime.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  pclose(p);
  return out;
}

// The qualified name of the function itself (outside template arguments and before its parameter list)
// lies in focrt::fw (but not the SIL hardware layer), focrt::foc or focrt::control.
bool is_firmware_symbol(const std::string& name) {
  int depth = 0;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '<') ++depth;
    if (c == '>') --depth;
    if (depth != 0) continue;
    if (c == '(') return false;
    if (i == 0 || name[i - 1] == ' ') {
      const std::string rest = name.substr(i);
      if (rest.rfind("focrt::fw::sil::", 0) == 0) return false;
      if (rest.rfind("focrt::fw::", 0) == 0 || rest.rfind("focrt::foc::", 0) == 0 ||
          rest.rfind("focrt::control::", 0) == 0)
        return true;
    }
  }
  return false;
}

}  // namespace

int main() {
  const std::string elf = FOCRT_FW_SELFTEST_ELF;
  if (FILE* f = std::fopen(elf.c_str(), "rb")) {
    std::fclose(f);
  } else {
    std::printf("missing %s (build the m4 preset)\n", elf.c_str());
    return 1;
  }
  const std::string out = run(std::string(FOCRT_QEMU) +
                              " -machine mps2-an386 -nographic -monitor none -serial none -icount shift=0"
                              " -semihosting-config enable=on,target=native -kernel " +
                              elf + " 2>&1 </dev/null");
  unsigned long steps = 0, instr = 0, ram = 0;
  const char* l = std::strstr(out.c_str(), "ISR steps");
  if (l == nullptr || std::sscanf(l, "ISR steps %lu instructions_per_isr_step %lu", &steps, &instr) != 2) {
    std::printf("could not parse the image output:\n%s\n", out.c_str());
    return 1;
  }
  if (const char* r = std::strstr(out.c_str(), "servo_ram_bytes"))
    std::sscanf(r, "servo_ram_bytes %lu", &ram);
  const bool pass = std::strstr(out.c_str(), "fw_selftest PASS") != nullptr;
  std::printf("Cortex-M4F (qemu mps2-an386, -icount shift=0, SysTick):\n");
  std::printf("  instructions per ISR step: %lu (average of %lu steps; goal <= 1000, stretch <= 600)%s\n",
              instr, steps, pass ? "" : "  [self-test FAILED]");

  unsigned long text = 0, data = 0, bss = 0;
  const std::string sz = run(std::string(FOCRT_ARM_SIZE) + " " + elf);
  const char* nl = std::strchr(sz.c_str(), '\n');
  if (nl != nullptr) std::sscanf(nl + 1, "%lu %lu %lu", &text, &data, &bss);
  std::printf("  fw_selftest image: text %lu B, data %lu B, bss %lu B (bss includes the 8 KiB stack)\n", text,
              data, bss);
  // Firmware proper: every symbol of focrt::fw (not ::sil), focrt::foc and focrt::control.
  const std::string nm = run(std::string(FOCRT_ARM_NM) + " -C -S --size-sort " + elf);
  unsigned long fw_text = 0;
  std::size_t pos = 0;
  while (pos < nm.size()) {
    const std::size_t end = nm.find('\n', pos);
    const std::string line = nm.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? nm.size() : end + 1;
    unsigned long addr = 0, size = 0;
    char type = 0;
    if (std::sscanf(line.c_str(), "%lx %lx %c", &addr, &size, &type) != 3) continue;
    if (type != 'T' && type != 't' && type != 'W' && type != 'w') continue;
    const std::size_t name_at = line.find(' ', line.find(' ', line.find(' ') + 1) + 1);
    const bool firmware = name_at != std::string::npos && is_firmware_symbol(line.substr(name_at + 1));
    if (firmware) fw_text += size;
  }
  std::printf("  firmware proper (servo + FOC + control code): text %lu B (goal <= 64 KiB)\n", fw_text);
  std::printf("  servo object RAM (sizeof Servo<Hal, float>): %lu B (goal RAM <= 16 KiB)\n", ram);
  return pass ? 0 : 1;
}
