// Freestanding libraries on the Cortex-M4F, float32: the transforms, SVPWM and the dq current loop run on
// the emulated MCU and are checked against independent computation written here (libm, not libs/foc).
// The current loop is closed around a discrete locked-rotor R-L model (zero-order-hold exact solution),
// and its step must track the designed first-order response. Exit status = number of failed checks.
#include <cmath>
#include <cstdint>

#include "focrt/foc/current_loop.hpp"
#include "focrt/foc/pi_design.hpp"
#include "focrt/foc/svpwm.hpp"
#include "focrt/foc/transforms.hpp"
#include "focrt/m4/semihosting.hpp"
#include "focrt/m4/systick.hpp"

namespace {

using namespace focrt;
using m4::sh_write;
using m4::sh_write_float;

int g_failures = 0;

void check(bool ok, const char* what, float value) {
  sh_write(ok ? "  ok   " : "  FAIL ");
  sh_write(what);
  sh_write(" = ");
  sh_write_float(value, 6);
  sh_write("\n");
  if (!ok) ++g_failures;
}

constexpr float kPi = 3.14159265358979f;

// Balanced set of amplitude 2 A through Clarke and Park: dq must be (2, 0) at every angle, and the
// inverse transforms must give the phases back.
void transforms() {
  float worst_dq = 0.0f;
  float worst_roundtrip = 0.0f;
  for (int k = 0; k < 360; ++k) {
    const float theta = 2.0f * kPi * static_cast<float>(k) / 360.0f;
    const float a = 2.0f * std::cos(theta);
    const float b = 2.0f * std::cos(theta - 2.0f * kPi / 3.0f);
    const float c = 2.0f * std::cos(theta + 2.0f * kPi / 3.0f);
    const foc::AlphaBeta<float> ab = foc::clarke(a, b);
    const foc::Dq<float> dq = foc::park(ab, std::sin(theta), std::cos(theta));
    worst_dq = std::fmax(worst_dq, std::fmax(std::fabs(dq.d - 2.0f), std::fabs(dq.q)));
    const foc::Abc<float> back = foc::inverse_clarke(foc::inverse_park(dq, std::sin(theta), std::cos(theta)));
    worst_roundtrip =
        std::fmax(worst_roundtrip, std::fmax(std::fabs(back.a - a), std::fmax(std::fabs(back.b - b), std::fabs(back.c - c))));
  }
  check(worst_dq < 1e-5f, "balanced set -> dq (2,0): worst error A", worst_dq);
  check(worst_roundtrip < 1e-5f, "abc -> dq -> abc: worst error A", worst_roundtrip);
}

// SVPWM at the hexagon's inscribed circle (|v| = Vbus/sqrt(3)) must be linear: the phase-to-star voltages
// rebuilt from the duties equal the inverse Clarke of the command.
void svpwm() {
  const float vbus = 24.0f;
  const float vmag = vbus / std::sqrt(3.0f);
  float worst = 0.0f;
  for (int k = 0; k < 360; ++k) {
    const float theta = 2.0f * kPi * static_cast<float>(k) / 360.0f;
    const foc::AlphaBeta<float> v{vmag * std::cos(theta), vmag * std::sin(theta)};
    const auto r = foc::svpwm_min_max(v, vbus);
    const float mean = (r.duty.a + r.duty.b + r.duty.c) / 3.0f;
    const float va = (r.duty.a - mean) * vbus;
    const float vb = (r.duty.b - mean) * vbus;
    worst = std::fmax(worst, std::fmax(std::fabs(va - v.alpha), std::fabs(vb - (-0.5f * v.alpha + 0.8660254f * v.beta))));
  }
  check(worst < 1e-3f, "SVPWM at Vbus/sqrt(3): worst phase voltage error V", worst);
}

// Current loop designed for 2 kHz at 40 kHz on R = 0.1 ohm, L = 50 uH: the q step must reach 63 % of its
// final value near one time constant 1/(2 pi f) (about 80 us) and not overshoot by more than 5 %.
void current_loop() {
  const float r_ohm = 0.1f;
  const float l_h = 50e-6f;
  const float ts = 1.0f / 40000.0f;
  const float bw = 2000.0f;
  auto config = foc::current_loop_config_from_bandwidth(r_ohm, l_h, l_h, 0.0f, ts, bw);
  if (!config) {
    check(false, "current loop config", 0.0f);
    return;
  }
  foc::CurrentLoop<float> loop(*config);
  // Exact zero-order-hold discretisation of di/dt = (v - R i)/L.
  const float alpha = std::exp(-r_ohm * ts / l_h);
  float iq = 0.0f;
  float v_applied = 0.0f;  // one-period computation delay, as on the MCU
  float peak = 0.0f;
  int crossing = -1;
  const float step_a = 5.0f;
  m4::systick_start();
  const uint32_t t0 = m4::systick_now();
  const int steps = 400;
  for (int n = 0; n < steps; ++n) {
    iq = alpha * iq + (1.0f - alpha) * v_applied / r_ohm;
    const auto out = loop.isr_update({0.0f, step_a}, {0.0f, iq}, 0.0f, 24.0f);
    v_applied = out.v_V.q;
    peak = std::fmax(peak, iq);
    if (crossing < 0 && iq >= 0.632f * step_a) crossing = n;
  }
  const uint32_t ticks = m4::systick_now() - t0;
  const float tau_us = static_cast<float>(crossing) * ts * 1e6f;
  const float designed_us = 1e6f / (2.0f * kPi * bw);
  check(std::fabs(iq - step_a) < 0.01f * step_a, "q current after 10 ms A", iq);
  check(peak <= 1.05f * step_a, "q current peak A (<= 5 % overshoot)", peak);
  check(std::fabs(tau_us - designed_us) <= 0.35f * designed_us, "63 % rise time us (designed 79.6)", tau_us);
  sh_write("  current-loop step: ");
  m4::sh_write_uint(static_cast<unsigned long>(ticks) * m4::kInstructionsPerTickIcount0 / steps);
  sh_write(" instructions per loop+model step (meaningful under -icount shift=0)\n");
}

}  // namespace

int main() {
  sh_write("libs self-test on Cortex-M4F (float32)\n");
  transforms();
  svpwm();
  current_loop();
  sh_write(g_failures == 0 ? "libs self-test PASS\n" : "libs self-test FAIL\n");
  return g_failures;
}
