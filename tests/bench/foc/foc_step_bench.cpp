// Host cost of one FOC current-control step (focrt::foc::isr_foc_step: Clarke, Park, the dq CurrentLoop
// with decoupling and the voltage limit, inverse Park at the delay-compensated angle, SVPWM), in float and
// double: with the default policies, which are what the firmware's ISR runs (fast_sin_cos, the advance by
// a short series, duties-only SVPWM), and with libm sin/cos at the advanced angle and svpwm_min_max. Inputs
// change every iteration (a rotating balanced current set with noise-like perturbation from a table) and
// every output is passed to DoNotOptimize, so nothing is hoisted or folded away. Also the seed's sector/T1/T2
// SVPWM alone.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstddef>

#include "focrt/foc/foc_step.hpp"

namespace {

using namespace focrt::foc;

constexpr std::size_t kInputs = 1024;  // power of two: index wraps with a mask

template <typename T>
struct Inputs {
  std::array<FocStepInput<T>, kInputs> in{};
  Inputs() {
    for (std::size_t k = 0; k < kInputs; ++k) {
      const double theta = 2.0 * 3.141592653589793 * static_cast<double>(k) / 97.0;
      const double amp = 5.0 + 3.0 * std::sin(static_cast<double>(k) * 0.37);
      FocStepInput<T>& x = in[k];
      x.i_a_A = T(amp * std::cos(theta + 0.2));
      x.i_b_A = T(amp * std::cos(theta + 0.2 - 2.0944));
      x.theta_rad = T(std::fmod(theta, 2.0 * 3.141592653589793));
      x.omega_rad_s = T(2000.0 + 500.0 * std::cos(static_cast<double>(k) * 0.11));
      x.vbus_V = T(24.0 + 0.5 * std::sin(static_cast<double>(k) * 0.05));
      x.i_ref_A = Dq<T>{T(0), T(6.0 + std::sin(static_cast<double>(k) * 0.07))};
    }
  }
};

template <typename T, class Config>
void bm_foc_step(benchmark::State& state, const Config& step_cfg) {
  static const Inputs<T> inputs;
  auto cfg = current_loop_config_from_bandwidth(T(0.1), T(30e-6), T(30e-6), T(0.004), T(25e-6), T(2000));
  CurrentLoop<T> loop(*cfg);
  std::size_t k = 0;
  for (auto _ : state) {
    auto out = isr_foc_step(loop, inputs.in[k & (kInputs - 1)], step_cfg);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
    ++k;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// libm sin/cos for the sample angle and again at the advanced one, svpwm_min_max.
template <typename T>
FocStepConfig<T, SvpwmMinMaxModulator<T>, RecomputeDelay<T>> libm_config() {
  FocStepConfig<T, SvpwmMinMaxModulator<T>, RecomputeDelay<T>> c;
  c.trig = TrigMode::kStd;
  c.delay.trig = TrigMode::kStd;
  return c;
}

template <typename T>
void bm_svpwm_sector_times(benchmark::State& state) {
  static const Inputs<T> inputs;
  std::size_t k = 0;
  for (auto _ : state) {
    const FocStepInput<T>& x = inputs.in[k & (kInputs - 1)];
    SvpwmResult<T> r = svpwm_sector_times(AlphaBeta<T>{x.i_a_A, x.i_b_A}, x.vbus_V);
    benchmark::DoNotOptimize(r);
    ++k;
  }
}

void BM_FocStep_float_firmware_policies(benchmark::State& s) {
  bm_foc_step<float>(s, FocStepConfig<float>{});
}
void BM_FocStep_float_libm_min_max(benchmark::State& s) {
  bm_foc_step<float>(s, libm_config<float>());
}
void BM_FocStep_double_firmware_policies(benchmark::State& s) {
  bm_foc_step<double>(s, FocStepConfig<double>{});
}
void BM_FocStep_double_libm_min_max(benchmark::State& s) {
  bm_foc_step<double>(s, libm_config<double>());
}
void BM_SvpwmSectorTimes_float(benchmark::State& s) {
  bm_svpwm_sector_times<float>(s);
}
void BM_SvpwmSectorTimes_double(benchmark::State& s) {
  bm_svpwm_sector_times<double>(s);
}

BENCHMARK(BM_FocStep_float_firmware_policies);
BENCHMARK(BM_FocStep_float_libm_min_max);
BENCHMARK(BM_FocStep_double_firmware_policies);
BENCHMARK(BM_FocStep_double_libm_min_max);
BENCHMARK(BM_SvpwmSectorTimes_float);
BENCHMARK(BM_SvpwmSectorTimes_double);

}  // namespace
