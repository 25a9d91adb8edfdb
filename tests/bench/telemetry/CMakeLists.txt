focrt_add_bench(NAME bench_telemetry_dds SOURCES telemetry_dds_bench.cpp LIBS focrt::cli focrt::telemetry)
