focrt_add_bench(NAME bench_transport_cycle SOURCES transport_cycle_bench.cpp LIBS focrt::cli focrt::transport
                focrt::sim)
