// The Cortex-M4F self-test image run under qemu-system-arm prints its figures, and the same
// scenario (selftest_scenario.hpp) run here in host SIL float32 must give the same figures. The two runs
// differ only in libm (newlib vs glibc sinf/cosf in the plant, a few ulps), which the closed loop keeps from
// growing. Stated tolerances (absolute): currents 1 mA, overshoot 0.01 %, positions 1e-4 rev (1.6 encoder
// counts), peak velocity 0.01 rev/s; counts and codes (fault code, periods to gates off, failed checks)
// exact.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "focrt/fw/sil/selftest_scenario.hpp"

namespace {

using Figures = std::vector<std::pair<std::string, double>>;

struct QemuRun {
  Figures figures;
  std::string output;
  int status = -1;
};

QemuRun run_qemu(const std::string& elf) {
  QemuRun r;
  const std::string cmd = std::string(FOCRT_QEMU) +
                          " -machine mps2-an386 -nographic -monitor none -serial none"
                          " -semihosting-config enable=on,target=native -kernel " +
                          elf + " 2>&1 </dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char line[512];
  while (std::fgets(line, sizeof line, p) != nullptr) {
    r.output += line;
    char name[128];
    double v = 0;
    if (std::sscanf(line, "FIG %127s %lf", name, &v) == 2) r.figures.emplace_back(name, v);
  }
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

Figures run_host() {
  Figures f;
  struct NoTimer {
    void begin() {}
    void end() {}
  } t;
  focrt::fw::sil::run_selftest<float>([&](const char* name, float v) { f.emplace_back(name, double(v)); }, t);
  return f;
}

// Absolute tolerance per figure; 0 = exact.
double tolerance(const std::string& name) {
  if (name == "current_iq_at_250us_A" || name == "current_iq_final_A") return 1e-3;
  if (name == "current_overshoot_pct") return 0.01;
  if (name == "position_error_rev" || name == "position_reported_rev") return 1e-4;
  if (name == "position_max_velocity_rev_s") return 0.01;
  return 0.0;
}

TEST(QemuVsSil, Float32SelftestFiguresAgreeWithHostSil) {
  const std::string elf = FOCRT_FW_SELFTEST_ELF;
  FILE* probe = std::fopen(elf.c_str(), "rb");
  ASSERT_NE(probe, nullptr) << "missing " << elf << ": build the cross preset (cmake --build --preset m4)";
  std::fclose(probe);
  const QemuRun q = run_qemu(elf);
  ASSERT_EQ(q.status, 0) << q.output;
  const Figures h = run_host();
  ASSERT_EQ(q.figures.size(), h.size()) << q.output;
  for (std::size_t i = 0; i < h.size(); ++i) {
    SCOPED_TRACE(h[i].first);
    ASSERT_EQ(q.figures[i].first, h[i].first);
    const double tol = tolerance(h[i].first);
    if (tol == 0.0) {
      EXPECT_EQ(q.figures[i].second, h[i].second);
    } else {
      EXPECT_NEAR(q.figures[i].second, h[i].second, tol);
    }
    RecordProperty(h[i].first, std::to_string(q.figures[i].second) + " vs " + std::to_string(h[i].second));
  }
}

}  // namespace
