focrt_add_bench(NAME bench_telemetry_dds SOURCES bench_telemetry_dds.cpp LIBS focrt::cli focrt::telemetry)
