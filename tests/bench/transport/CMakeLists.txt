focrt_add_bench(NAME bench_transport_cycle SOURCES transport_cycle_bench.cpp LIBS focrt::transport focrt::sim)
