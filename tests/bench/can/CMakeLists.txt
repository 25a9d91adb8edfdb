focrt_add_bench(NAME bench_can_simbus SOURCES simbus_bench.cpp LIBS focrt::can)
