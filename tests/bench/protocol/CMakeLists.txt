if(NOT TARGET benchmark::benchmark)
  message(STATUS "Google Benchmark not found: bench_protocol not built")
  return()
endif()
focrt_add_bench(NAME bench_protocol SOURCES protocol_bench.cpp
                LIBS focrt::protocol benchmark::benchmark benchmark::benchmark_main)
