# ns per FOC current-control step (Clarke + Park + CurrentLoop (2 PI) + inverse Park + SVPWM), float and
# double, on the host. Built only when Google Benchmark is installed.
if(TARGET benchmark::benchmark)
  focrt_add_bench(NAME bench_foc SOURCES foc_step_bench.cpp LIBS focrt::foc benchmark::benchmark
                  benchmark::benchmark_main)
endif()
