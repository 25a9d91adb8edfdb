// Plant steps per second: one MotorPlant::step_pwm_period (inverter + N RK4 substeps of the PMSM + thermal)
// plus the current and encoder reads a SIL ISR takes, in float and double. items_per_second = PWM periods
// simulated per wall second; at 40 kHz, items_per_second / 40000 is simulated seconds per wall second.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "focrt/motor/plant.hpp"
#include "focrt/motor/presets.hpp"

namespace fm = focrt::motor;

namespace {

template <typename T>
void bm_plant_period(benchmark::State& state, fm::GateState gates) {
  fm::PlantConfig<T> c;
  c.motor = fm::x4114_class<T>();
  fm::MotorPlant<T> plant(c);
  plant.motor().lock_speed(T(300));
  const int substeps = static_cast<int>(state.range(0));
  T phase = T(0);
  for (auto _ : state) {
    // A rotating duty pattern, so every period does real work.
    phase += T(0.1);
    if (phase > T(6.283)) phase -= T(6.283);
    const fm::Abc<T> d{T(0.5) + T(0.2) * std::cos(phase), T(0.5) + T(0.2) * std::cos(phase - T(2.0944)),
                       T(0.5) + T(0.2) * std::cos(phase + T(2.0944))};
    const auto& out = plant.step_pwm_period(d, gates, T(24), T(0), substeps);
    benchmark::DoNotOptimize(out);
    auto s = plant.sample_currents();
    auto e = plant.sample_encoder();
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(e);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["sim_s_per_wall_s_at_40kHz"] =
      benchmark::Counter(static_cast<double>(state.iterations()) / 40000.0, benchmark::Counter::kIsRate);
}

void bm_plant_double(benchmark::State& s) {
  bm_plant_period<double>(s, fm::GateState::kEnabled);
}
void bm_plant_float(benchmark::State& s) {
  bm_plant_period<float>(s, fm::GateState::kEnabled);
}
void bm_plant_double_freewheel(benchmark::State& s) {
  bm_plant_period<double>(s, fm::GateState::kDisabled);
}
void bm_plant_float_freewheel(benchmark::State& s) {
  bm_plant_period<float>(s, fm::GateState::kDisabled);
}

}  // namespace

BENCHMARK(bm_plant_double)->Arg(1)->Arg(4)->Arg(8)->Arg(16);
BENCHMARK(bm_plant_float)->Arg(1)->Arg(4)->Arg(8)->Arg(16);
BENCHMARK(bm_plant_double_freewheel)->Arg(8);
BENCHMARK(bm_plant_float_freewheel)->Arg(8);
