focrt_add_bench(NAME bench_ipc_observer_ring SOURCES observer_ring_bench.cpp LIBS focrt::ipc)
