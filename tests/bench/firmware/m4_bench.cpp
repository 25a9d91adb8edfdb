// Cortex-M4F figures for ./dev bench: runs the firmware self-test image under
//   qemu-system-arm -machine mps2-an386 -icount shift=0
// (one instruction = 1 ns of virtual time; SysTick at 25 MHz = 40 instructions per tick) and prints the
// image's measured average instructions per servo ISR step, then where they go, then the image's section
// sizes and the share of text that is the firmware proper (servo, FOC, control) rather than the plant model
// and the runtime.
//
// The breakdown runs the same image once more with QEMU's execution log restricted to the ISR's code
// (Servo::isr_step and every function it calls, found in the disassembly): each executed translation block
// counts its instructions, and each instruction address is charged to a part of the step by its inline
// call chain (addr2line -i; the image carries DWARF, which does not change its code). The log's total per
// step is printed beside the SysTick figure; they agree when nothing outside the ISR shares its code.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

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

struct Symbol {
  unsigned long addr = 0;
  unsigned long size = 0;
  std::string name;
};

// Every function symbol of the image (nm -C -S), by address.
std::map<unsigned long, Symbol> function_symbols(const std::string& elf) {
  std::map<unsigned long, Symbol> out;
  const std::string nm = run(std::string(FOCRT_ARM_NM) + " -C -S " + elf);
  std::size_t pos = 0;
  while (pos < nm.size()) {
    const std::size_t end = nm.find('\n', pos);
    const std::string line = nm.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? nm.size() : end + 1;
    Symbol sym;
    char type = 0;
    int name_at = 0;
    if (std::sscanf(line.c_str(), "%lx %lx %c %n", &sym.addr, &sym.size, &type, &name_at) != 3) continue;
    if (type != 'T' && type != 't' && type != 'W' && type != 'w') continue;
    sym.addr &= ~1ul;  // the Thumb bit
    sym.name = line.substr(static_cast<std::size_t>(name_at));
    out[sym.addr] = sym;
  }
  return out;
}

// The ISR's functions: Servo<...>::isr_step() and, transitively, every function it branches to with bl.
std::vector<Symbol> isr_functions(const std::string& elf, const std::map<unsigned long, Symbol>& syms) {
  std::vector<Symbol> todo;
  for (const auto& [a, sym] : syms)
    if (sym.name.find("::Servo<") != std::string::npos && sym.name.find(">::isr_step()") != std::string::npos)
      todo.push_back(sym);
  std::set<unsigned long> seen;
  std::vector<Symbol> out;
  while (!todo.empty()) {
    const Symbol f = todo.back();
    todo.pop_back();
    if (!seen.insert(f.addr).second) continue;
    out.push_back(f);
    char range[96];
    std::snprintf(range, sizeof range, " --start-address=0x%lx --stop-address=0x%lx ", f.addr,
                  f.addr + f.size);
    const std::string dis = run(std::string(FOCRT_ARM_OBJDUMP) + " -d" + range + elf);
    std::size_t pos = 0;
    while ((pos = dis.find("\tbl\t", pos)) != std::string::npos) {
      pos += 4;
      const unsigned long target = std::strtoul(dis.c_str() + pos, nullptr, 16);
      const auto it = syms.find(target);
      if (it != syms.end()) todo.push_back(it->second);
    }
  }
  return out;
}

// Strips template arguments: "a::B<c<d>>::f(int)" -> "a::B::f(int)".
std::string without_templates(const std::string& s) {
  std::string out;
  int depth = 0;
  for (const char c : s) {
    if (c == '<') ++depth;
    if (depth == 0) out += c;
    if (c == '>' && depth > 0) --depth;
  }
  return out;
}

// The part of the ISR step a function belongs to; empty when it is a helper that belongs to its caller.
const char* part_of(const std::string& function) {
  const std::string f = without_templates(function);
  auto has = [&](const char* s) { return f.find(s) != std::string::npos; };
  if (has("foc::CurrentLoop::") || has("foc::Pi::")) return "current loop (libs/foc CurrentLoop)";
  if (has("foc::isr_foc_output") || has("foc::svpwm_duties") || has("Delay::advance"))
    return "delay compensation + inverse Park + SVPWM";
  if (has("foc::fast_sin_cos") || has("foc::isr_foc_measure")) return "sin/cos, Clarke, Park";
  if (has("foc::isr_foc_current_step")) return "current loop (libs/foc CurrentLoop)";
  if (has("::Servo::isr_encoder") || has("control::EncoderPll::")) return "encoder / PLL";
  if (has("::Servo::position_torque") || has("control::TrajectoryLimiter::") || has("control::PositionLaw::"))
    return "trajectory + position law";
  if (has("::Servo::run_current") || has("foc::FieldWeakening::")) return "dq references and limits";
  if (has("::Servo::output(")) return "duties + gates to the HAL";
  if (has("::Servo::isr_safety") || has("::Servo::enter_fault")) return "safety checks + watchdog";
  if (has("::Servo::handle_command")) return "command handling";
  if (has("::Servo::publish")) return "status publication";
  if (has("::Servo::isr_step")) return "rest of isr_step (buffers, HAL reads, limits, mode switch)";
  return "";
}

struct Breakdown {
  unsigned long total = 0;
  std::vector<std::pair<std::string, unsigned long>> parts;
};

// Instructions per part over the whole self-test, from QEMU's execution log of the ISR's functions.
bool isr_breakdown(const std::string& elf, Breakdown& out) {
  const auto syms = function_symbols(elf);
  const std::vector<Symbol> fns = isr_functions(elf, syms);
  if (fns.empty()) return false;
  std::string filter;
  for (const Symbol& f : fns) {
    char r[64];
    std::snprintf(r, sizeof r, "%s0x%lx+0x%lx", filter.empty() ? "" : ",", f.addr, f.size);
    filter += r;
  }
  // in_asm lists each translated block's instructions; exec logs each execution of a block (nochain: every
  // one). A block's "Trace" line follows its translation, so the host address ties the two together.
  FILE* p = popen((std::string(FOCRT_QEMU) +
                   " -machine mps2-an386 -nographic -monitor none -serial none -icount shift=0"
                   " -semihosting-config enable=on,target=native -d in_asm,exec,nochain -dfilter " +
                   filter + " -D /dev/stderr -kernel " + elf + " 2>&1 >/dev/null </dev/null")
                      .c_str(),
                  "r");
  if (p == nullptr) return false;
  std::map<std::string, std::vector<unsigned long>> blocks;
  std::map<unsigned long, unsigned long> executed;  // instruction address -> times
  std::vector<unsigned long> pending;
  bool in_block = false;
  char line[512];
  while (std::fgets(line, sizeof line, p) != nullptr) {
    if (std::strncmp(line, "IN:", 3) == 0) {
      pending.clear();
      in_block = true;
    } else if (in_block && std::strncmp(line, "0x", 2) == 0) {
      pending.push_back(std::strtoul(line, nullptr, 16));
    } else if (std::strncmp(line, "Trace ", 6) == 0) {
      char host[64];
      if (std::sscanf(line, "Trace %*[^:]: %63s", host) != 1) continue;
      if (in_block) {
        blocks[host] = pending;
        in_block = false;
      }
      for (const unsigned long a : blocks[host]) ++executed[a];
    }
  }
  pclose(p);
  if (executed.empty()) return false;
  // Inline call chains of every executed address, innermost first.
  const std::string list = "/tmp/focrt_bench_fw_m4_addresses.txt";
  if (FILE* f = std::fopen(list.c_str(), "w")) {
    for (const auto& [a, n] : executed) std::fprintf(f, "0x%lx\n", a);
    std::fclose(f);
  }
  const std::string chains = run(std::string(FOCRT_ARM_ADDR2LINE) + " -e " + elf + " -a -f -i -C < " + list);
  std::remove(list.c_str());
  std::map<std::string, unsigned long> by_part;
  std::size_t pos = 0;
  unsigned long addr = 0;
  bool charged = true;
  auto charge = [&](const std::string& part) {
    by_part[part] += executed.count(addr) != 0 ? executed[addr] : 0;
    charged = true;
  };
  bool function_line = true;  // after an address, lines alternate: function, file:line
  while (pos < chains.size()) {
    const std::size_t end = chains.find('\n', pos);
    const std::string l = chains.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? chains.size() : end + 1;
    if (l.rfind("0x", 0) == 0) {
      if (!charged) charge("other");
      addr = std::strtoul(l.c_str(), nullptr, 16);
      charged = false;
      function_line = true;
      continue;
    }
    if (function_line && !charged) {
      const char* part = part_of(l);
      if (*part != 0) charge(part);
    }
    function_line = !function_line;
  }
  if (!charged) charge("other");
  for (const auto& [part, n] : by_part) {
    out.total += n;
    out.parts.emplace_back(part, n);
  }
  std::sort(out.parts.begin(), out.parts.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  return true;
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
  std::printf("  instructions per ISR step: %lu (average of %lu steps; goal <= 600)%s\n", instr, steps,
              pass ? "" : "  [self-test FAILED]");
  Breakdown b;
  if (steps != 0 && isr_breakdown(elf, b)) {
    std::printf("  where they go (QEMU execution log of the ISR's code, %.1f per step in all):\n",
                double(b.total) / double(steps));
    for (const auto& [part, n] : b.parts)
      std::printf("    %6.1f  %s\n", double(n) / double(steps), part.c_str());
  } else {
    std::printf("  (no breakdown: the execution log could not be read)\n");
  }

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
