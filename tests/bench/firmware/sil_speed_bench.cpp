// SIL speed: simulated seconds per wall-clock second for one motor controller (servo ISR + plant, 40 kHz,
// 2 RK4 substeps per period, main-loop poll at 1 kHz), float and double, in velocity and current modes.
#include <time.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "focrt/fw/sil/sil_controller.hpp"
#include "focrt/motor/presets.hpp"

namespace {

struct Speed {
  double per_wall;
  double per_cpu;
};

double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

template <typename T>
Speed sim_speed(bool velocity_mode, double sim_seconds, int substeps) {
  using namespace focrt;
  const auto plant = fw::sil::plant_config_for(motor::x4114_class<T>());
  fw::sil::SilOptions<T> opt;
  opt.substeps = substeps;
  fw::sil::SilController<T> sil(plant, fw::sil::servo_config_for(plant), opt);
  fw::ServoCommand<T> c;
  c.watchdog_timeout_s = std::numeric_limits<T>::quiet_NaN();
  if (velocity_mode) {
    c.mode = fw::Mode::kPosition;
    c.velocity_rev_s = T(20);
    c.accel_limit_rev_s2 = T(200);
  } else {
    c.mode = fw::Mode::kCurrent;
    c.i_q_A = T(2);
  }
  sil.command(c);
  const std::uint32_t n = sil.periods_for(T(sim_seconds));
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_s();
  sil.run(n);
  const double cpu = cpu_s() - c0;
  const auto t1 = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(t1 - t0).count();
  if (sil.status().fault != fw::Fault::kNone)
    std::printf("  (fault %d during run)\n", int(sil.status().fault));
  return {sim_seconds / wall, sim_seconds / cpu};
}

template <typename T>
void report(const char* type, bool velocity_mode, int substeps) {
  const Speed s = sim_speed<T>(velocity_mode, 4.0, substeps);
  std::printf("  %-6s %-8s mode, %d RK4 substep%s: %7.1f simulated s per wall s (%7.1f per CPU s)\n", type,
              velocity_mode ? "velocity" : "current", substeps, substeps == 1 ? " " : "s", s.per_wall,
              s.per_cpu);
}

}  // namespace

int main() {
  std::printf("SIL speed, one motor (servo ISR + plant) at 40 kHz (goal >= 50x real time):\n");
  report<float>("float", true, 1);
  report<float>("float", false, 1);
  report<double>("double", true, 1);
  report<float>("float", true, 2);
  report<double>("double", true, 2);
  return 0;
}
