# Plant throughput: PWM periods per second (one period = N RK4 substeps of the PMSM plus inverter and
# sensors), float and double, switching and freewheeling. Built only when Google Benchmark is installed.
if(TARGET benchmark::benchmark)
  focrt_add_bench(NAME bench_motor_plant SOURCES plant_bench.cpp LIBS focrt::motor benchmark::benchmark
                  benchmark::benchmark_main)
endif()
